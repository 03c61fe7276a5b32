//! `glint bench MESH.obj`: reads the mesh (only `v` and `f` count), runs the library's
//! benchmark and prints its report as text or as one JSON object.

use crate::cli::BenchArgs;
use anyhow::{Context, Result};
use glint::bench::{BenchOptions, BenchReport, KindTiming};
use glint::math::Vec3;
use glint::obj::{self, Records};
use std::fmt::Write as _;
use std::io::Write;

/// Runs `glint bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    // Hardening (issue 9): the shared memory budget before any buffer is made, and the
    // mesh read as a bounded regular file (no FIFO, no /dev/zero, no empty mesh).
    glint::limits::check_pixels(args.width, args.height, glint::limits::BENCH_BYTES_PER_PIXEL)
        .map_err(anyhow::Error::msg)?;
    let mesh = obj::read_file(&args.mesh, Records::PositionsOnly)?;
    let options = BenchOptions {
        width: args.width,
        height: args.height,
        fov: args.fov,
        camera: args.camera.map(|c| (Vec3::new(c[0], c[1], c[2]), Vec3::new(c[3], c[4], c[5]))),
        light: args.light.map(Vec3::from),
        traversal: args.traversal,
        quality: args.quality,
        ftz: args.ftz,
        stats: args.stats,
    };
    if let Some((p, t)) = options.camera
        && p == t
    {
        anyhow::bail!("--camera: the position and the target must differ");
    }
    let report = glint::bench::run(&mesh, &options, args.frames, args.threads)
        .context("cannot start the bench threads")?;
    let name = args.mesh.display().to_string();
    let out = if args.json { json(&name, &report) } else { text_report(&name, &report) };
    std::io::stdout().lock().write_all(out.as_bytes())?;
    Ok(())
}

/// `x` with 9 significant digits, as C's `%.9g` writes it (but with the exponent unpadded).
pub fn g9(x: f32) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let x = f64::from(x);
    let exp = x.abs().log10().floor() as i32;
    if !(-5..9).contains(&exp) {
        let s = format!("{x:.8e}");
        // Trim the mantissa's trailing zeros, as %g does.
        return match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        };
    }
    let s = format!("{x:.*}", (8 - exp).max(0) as usize);
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

fn triple(v: Vec3) -> String {
    format!("{},{},{}", g9(v.x), g9(v.y), g9(v.z))
}

fn mib(bytes: usize) -> f64 {
    bytes as f64 / (1 << 20) as f64
}

fn text_report(name: &str, r: &BenchReport) -> String {
    let s = &r.setup;
    let c = &r.checksums;
    let mut out = String::new();
    let kind = |out: &mut String, label: &str, k: &KindTiming| {
        let _ = writeln!(
            out,
            "{label:<15} {:>8.2} Mrays/s  ({} rays, median {:.2} ms)",
            k.mrays_per_s(),
            k.rays,
            k.median_s * 1e3
        );
    };
    let _ = writeln!(out, "{name}: {} triangles", r.triangles);
    let _ = writeln!(
        out,
        "{}x{}, fov {}, camera {},{} light {}",
        s.width,
        s.height,
        g9(s.fov()),
        triple(s.pos),
        triple(s.target),
        triple(s.light)
    );
    let _ = writeln!(
        out,
        "BVH ({}): built in {:.1} ms (median of 3), {} nodes, {:.2} MiB (mesh with triangles {:.2} MiB)",
        r.quality.name(),
        r.build_s * 1e3,
        r.bvh_nodes,
        mib(r.bvh_bytes),
        mib(r.mesh_bytes)
    );
    let _ = writeln!(
        out,
        "traversal {}: {} wide nodes of {:.2} children on average, {:.2} MiB with triangle packets",
        r.traversal.name(),
        r.wide_nodes,
        r.wide_children as f64 / r.wide_nodes.max(1) as f64,
        mib(r.wide_bytes)
    );
    let _ = writeln!(out, "{} threads, median of {} frames after 1 warm-up:", r.threads, r.frames);
    kind(&mut out, "primary", &r.primary);
    kind(&mut out, "shadow", &r.shadow);
    kind(&mut out, "diffuse", &r.diffuse);
    kind(&mut out, "primary packets", &r.primary_packets);
    kind(&mut out, "shadow packets", &r.shadow_packets);
    let _ = writeln!(
        out,
        "checksums: primary hits {}, primary id sum {}, occluded {}, diffuse hits {}, \
         diffuse id sum {}",
        c.primary_hits, c.primary_id_sum, c.occluded, c.diffuse_hits, c.diffuse_id_sum
    );
    let (ph, pid, po) = r.packet_checksums;
    let _ =
        writeln!(out, "packet checksums: primary hits {ph}, primary id sum {pid}, occluded {po}");
    if let Some(stats) = &r.stats {
        let rays = [r.primary.rays, r.shadow.rays, r.diffuse.rays];
        for ((label, st), n) in ["primary", "shadow", "diffuse"].iter().zip(stats).zip(rays) {
            let per = |v: u64| if n > 0 { v as f64 / n as f64 } else { 0.0 };
            let _ = writeln!(
                out,
                "stats {label:<8} {:>7.2} nodes {:>7.2} triangles per ray",
                per(st.nodes),
                per(st.prims)
            );
        }
    }
    out
}

/// A JSON string literal.
fn json_str(s: &str) -> String {
    let mut out = String::from("\"");
    for ch in s.chars() {
        match ch {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn json(name: &str, r: &BenchReport) -> String {
    let s = &r.setup;
    let c = &r.checksums;
    let v = |v: Vec3| format!("[{}, {}, {}]", g9(v.x), g9(v.y), g9(v.z));
    // Totals over frame 0's rays of each kind, or null.
    let stats = r.stats.map_or_else(
        || "null".to_string(),
        |s| {
            let k = |t: &glint::accel::TraversalStats| {
                format!("{{\"nodes\": {}, \"prims\": {}}}", t.nodes, t.prims)
            };
            format!(
                "{{\"primary\": {}, \"shadow\": {}, \"diffuse\": {}}}",
                k(&s[0]),
                k(&s[1]),
                k(&s[2])
            )
        },
    );
    let kind = |k: &KindTiming| {
        format!(
            "{{\"rays\": {}, \"median_ms\": {:.4}, \"mrays_per_s\": {:.3}}}",
            k.rays,
            k.median_s * 1e3,
            k.mrays_per_s()
        )
    };
    format!(
        "{{\"mesh\": {}, \"triangles\": {}, \"width\": {}, \"height\": {}, \"fov\": {}, \
         \"camera\": {{\"position\": {}, \"target\": {}}}, \"light\": {}, \
         \"bvh\": {{\"quality\": {}, \"build_ms\": {:.3}, \"nodes\": {}, \"bytes\": {}, \"mesh_bytes\": {}}}, \
         \"traversal\": {}, \"wide\": {{\"nodes\": {}, \"children\": {}, \"bytes\": {}}}, \"stats\": {}, \
         \"threads\": {}, \"frames\": {}, \"primary\": {}, \"shadow\": {}, \"diffuse\": {}, \
         \"primary_packets\": {}, \"shadow_packets\": {}, \
         \"packet_checksums\": {{\"primary_hits\": {}, \"primary_id_sum\": {}, \"occluded\": {}}}, \
         \"checksums\": {{\"primary_hits\": {}, \"primary_id_sum\": {}, \"occluded\": {}, \
         \"diffuse_hits\": {}, \"diffuse_id_sum\": {}}}}}\n",
        json_str(name),
        r.triangles,
        s.width,
        s.height,
        g9(s.fov()),
        v(s.pos),
        v(s.target),
        v(s.light),
        json_str(r.quality.name()),
        r.build_s * 1e3,
        r.bvh_nodes,
        r.bvh_bytes,
        r.mesh_bytes,
        json_str(&r.traversal.name()),
        r.wide_nodes,
        r.wide_children,
        r.wide_bytes,
        stats,
        r.threads,
        r.frames,
        kind(&r.primary),
        kind(&r.shadow),
        kind(&r.diffuse),
        kind(&r.primary_packets),
        kind(&r.shadow_packets),
        r.packet_checksums.0,
        r.packet_checksums.1,
        r.packet_checksums.2,
        c.primary_hits,
        c.primary_id_sum,
        c.occluded,
        c.diffuse_hits,
        c.diffuse_id_sum
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nine_significant_digits_like_printf_g() {
        assert_eq!(g9(0.0), "0");
        assert_eq!(g9(1.0), "1");
        assert_eq!(g9(-14.0), "-14");
        assert_eq!(g9(0.1), "0.100000001");
        assert_eq!(g9(123456.79), "123456.789");
        assert_eq!(g9(1e10), "1e10");
        assert_eq!(g9(1.5e-7), "1.50000005e-7");
        assert_eq!(json_str("a\"b\\c\n"), "\"a\\\"b\\\\c\\u000a\"");
    }
}
