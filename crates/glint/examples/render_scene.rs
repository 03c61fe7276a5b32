//! Renders a scene file to an image with the library alone: the pipeline in ten lines.
//! `cargo run --release -p glint --example render_scene -- scenes/default.toml out.png`

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (input, output) = match &args[..] {
        [_, input, output] => (input, output),
        _ => return Err("usage: render_scene SCENE.toml OUT.png".into()),
    };
    let desc = glint::desc::parse_file(input.as_ref())?;
    let scene = glint::Scene::build(&desc)?;
    let (film, stats) = glint::render(
        &scene,
        &glint::Camera::of(&desc),
        &desc.render,
        &glint::RenderOptions::default(),
    )?;
    glint::output::write_image(output.as_ref(), &film, desc.render.exposure)?;
    println!("{output}: {} rays in {:.3} s", stats.rays, stats.seconds);
    Ok(())
}
