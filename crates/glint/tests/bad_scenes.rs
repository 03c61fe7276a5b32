//! Every way a scene file can be wrong gives one exact, located message, and no input at
//! all (hand-written or mutated) makes the parser panic.

use glint::desc::parse_str;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

/// Prefixes a scene with a material `m` (4 lines), so that objects can name it; the
/// object snippet then starts on line 5.
macro_rules! with_m {
    ($text:literal) => {
        concat!("[[materials]]\nname = \"m\"\ntype = \"diffuse\"\n\n", $text)
    };
}

/// (scene text, the exact `Display` of the error it must give).
const CASES: &[(&str, &str)] = &[
    // TOML itself.
    ("[render\nwidth = 1\n", "scene.toml:1: invalid TOML: unclosed table, expected `]`"),
    ("[render]\nwidth = 64\nwidth = 32\n", "scene.toml:3: invalid TOML: duplicate key `width`"),
    (
        "[camera]\nfov = \n",
        "scene.toml:2: invalid TOML: string values must be quoted, expected literal string",
    ),
    // Top level.
    (
        "[render]\nwidth = 64\n\n[colour]\nx = 1\n",
        "scene.toml:4: colour: unknown field (expected one of: render, camera, sky, lights, \
         textures, materials, objects, animation)",
    ),
    (
        "\"a b\" = 1\n",
        "scene.toml:1: \"a b\": unknown field (expected one of: render, camera, sky, lights, \
         textures, materials, objects, animation)",
    ),
    ("render = 5\n", "scene.toml:1: render must be a table"),
    ("[[render]]\nwidth = 5\n", "scene.toml:1: render must be a table"),
    ("lights = 5\n", "scene.toml:1: lights must be an array of tables"),
    ("[objects]\ntype = \"sphere\"\n", "scene.toml:1: objects must be an array of tables"),
    ("objects = [1]\n", "scene.toml:1: objects[0] must be a table"),
    ("sky = 5\n", "scene.toml:1: sky must be a table"),
    // [sky]
    ("[sky]\nzenith = [0, 0, 1]\n", "scene.toml:1: sky.horizon is required"),
    ("[sky]\nhorizon = [0, 0, 1]\n", "scene.toml:1: sky.zenith is required"),
    (
        "[render]\nwidth = 8\n\n[sky]\n",
        "scene.toml:4: sky needs sky.image, or sky.zenith and sky.horizon",
    ),
    (
        "[sky]\nimage = \"sky.hdr\"\nzenith = [0, 0, 1]\n",
        "scene.toml:3: sky.zenith cannot be combined with sky.image",
    ),
    (
        "[sky]\nzenith = [0, 0, 1]\nhorizon = [1, 1, 1]\nscale = 2\n",
        "scene.toml:4: sky.scale only applies to sky.image",
    ),
    (
        "[sky]\nimage = \"sky.hdr\"\nscale = -1\n",
        "scene.toml:3: sky.scale must be >= 0 and <= 1e18",
    ),
    ("[sky]\nimage = \"\"\n", "scene.toml:2: sky.image must not be empty"),
    ("[sky]\nimage = 1\n", "scene.toml:2: sky.image must be a string"),
    ("[sky]\nzenith = [0, 0, 1]\nhorizon = [1, -1, 1]\n", "scene.toml:3: sky.horizon must be >= 0"),
    (
        "[sky]\ncolor = [1, 1, 1]\n",
        "scene.toml:2: sky.color: unknown field (expected one of: image, scale, zenith, horizon)",
    ),
    // [render]
    (
        "[render]\nwidth = 64\nwidht = 64\n",
        "scene.toml:3: render.widht: unknown field (expected one of: width, height, integrator, \
         max_depth, samples, background, ambient, area_lights, exposure, seed)",
    ),
    ("[render]\nwidth = \"big\"\n", "scene.toml:2: render.width must be an integer"),
    ("[render]\nheight = 512.0\n", "scene.toml:2: render.height must be an integer"),
    ("[render]\nwidth = 0\n", "scene.toml:2: render.width must be >= 1"),
    ("[render]\nheight = 40000\n", "scene.toml:2: render.height must be <= 32768"),
    (
        "[render]\nwidth = 99999999999999999999999999999999999999999\n",
        "scene.toml:2: render.width must be <= 32768",
    ),
    (
        "[render]\nwidth = 32768\nheight = 32768\n",
        "scene.toml:2: render.width x render.height = 32768 x 32768 needs 12288 MiB of film, \
         over the 2048 MiB limit",
    ),
    (
        "[render]\nheight = 20000\nwidth = 9000\n",
        "scene.toml:3: render.width x render.height = 9000 x 20000 needs 2060 MiB of film, \
         over the 2048 MiB limit",
    ),
    ("[render]\nsamples = 0\n", "scene.toml:2: render.samples must be >= 1"),
    ("[render]\nmax_depth = 0\n", "scene.toml:2: render.max_depth must be >= 1"),
    ("[render]\nmax_depth = 4294967296\n", "scene.toml:2: render.max_depth must be <= 4294967295"),
    ("[render]\nseed = -1\n", "scene.toml:2: render.seed must be >= 0"),
    (
        "[render]\nintegrator = \"bidir\"\n",
        "scene.toml:2: render.integrator: unknown integrator \"bidir\" (expected one of: \
         whitted, path)",
    ),
    ("[render]\nintegrator = 1\n", "scene.toml:2: render.integrator must be a string"),
    ("[render]\narea_lights = 1\n", "scene.toml:2: render.area_lights must be a boolean"),
    ("[render]\nexposure = inf\n", "scene.toml:2: render.exposure must be finite"),
    ("[render]\nexposure = [1]\n", "scene.toml:2: render.exposure must be a number"),
    ("[render]\nbackground = [0, -0.1, 0]\n", "scene.toml:2: render.background must be >= 0"),
    ("[render]\nambient = [0, nan, 0]\n", "scene.toml:2: render.ambient must be finite"),
    ("[render]\nambient = [1, 1]\n", "scene.toml:2: render.ambient must be an array of 3 numbers"),
    (
        "[render]\nbackground = 0.5\n",
        "scene.toml:2: render.background must be an array of 3 numbers",
    ),
    // [camera]
    ("[camera]\nfov = 0\n", "scene.toml:2: camera.fov must be > 0 and < 180"),
    ("[camera]\nfov = 180\n", "scene.toml:2: camera.fov must be > 0 and < 180"),
    ("[camera]\nfov = nan\n", "scene.toml:2: camera.fov must be finite"),
    ("[camera]\nfov = 1e39\n", "scene.toml:2: camera.fov must be finite"),
    (
        "[camera]\nposition = [1, 2, 3]\nlook_at = [1, 2, 3]\n",
        "scene.toml:3: camera.look_at must differ from camera.position",
    ),
    (
        "[camera]\nposition = [0, 0, -1]\n",
        "scene.toml:2: camera.look_at must differ from camera.position",
    ),
    (
        "[camera]\nposition = [0, 0, 0]\nlook_at = [0, 5, 0]\n",
        "scene.toml:3: camera.up must not be parallel to the view direction \
         (camera.look_at - camera.position)",
    ),
    (
        "[camera]\nup = [0, 0, -2]\nfov = 60\n",
        "scene.toml:2: camera.up must not be parallel to the view direction \
         (camera.look_at - camera.position)",
    ),
    ("[camera]\nup = [0, 0, 0]\n", "scene.toml:2: camera.up must be non-zero"),
    (
        "[camera]\nposition = [0, 0]\n",
        "scene.toml:2: camera.position must be an array of 3 numbers",
    ),
    ("[camera]\naperture = -0.5\n", "scene.toml:2: camera.aperture must be >= 0"),
    ("[camera]\nfocus_distance = 0\n", "scene.toml:2: camera.focus_distance must be > 0"),
    (
        "[camera]\nfocal_length = 50\n",
        "scene.toml:2: camera.focal_length: unknown field (expected one of: position, look_at, \
         up, fov, aperture, focus_distance)",
    ),
    // [[lights]]
    ("[[lights]]\nposition = [0, 0, 0]\n", "scene.toml:1: lights[0].type is required"),
    (
        "[[lights]]\ntype = \"area\"\n",
        "scene.toml:2: lights[0].type: unknown type \"area\" (expected one of: point, spot, \
         directional)",
    ),
    (
        "[[lights]]\ntype = \"point\"\nintensity = [1, 1, 1]\n",
        "scene.toml:1: lights[0].position is required",
    ),
    (
        "[[lights]]\ntype = \"point\"\nposition = [0, 0, 0]\nintensity = [1, 1, 1]\n\n\
         [[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]\nirradiance = [1, 1, 1]\n",
        "scene.toml:8: lights[1].direction must be non-zero",
    ),
    (
        "[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\n",
        "scene.toml:1: lights[0].irradiance is required",
    ),
    (
        "[[lights]]\ntype = \"point\"\nposition = [0, 0, 0]\nintensity = [1, 1, 1]\n\
         direction = [0, -1, 0]\n",
        "scene.toml:5: lights[0].direction: unknown field (expected one of: type, position, \
         intensity)",
    ),
    (
        "[[lights]]\ntype = \"point\"\nposition = [0, 0, 0]\nintensity = [1, -1, 1]\n",
        "scene.toml:4: lights[0].intensity must be >= 0",
    ),
    (
        "[[lights]]\ntype = \"spot\"\nposition = [0, 0, 0]\ndirection = [0, -1, 0]\n\
         intensity = [1, 1, 1]\ncone_angle = 180\n",
        "scene.toml:6: lights[0].cone_angle must be >= 0 and < 180",
    ),
    (
        "[[lights]]\ntype = \"spot\"\nposition = [0, 0, 0]\ndirection = [0, -1, 0]\n\
         intensity = [1, 1, 1]\nfalloff_angle = 20\n",
        "scene.toml:6: lights[0].falloff_angle must be >= lights[0].cone_angle (30)",
    ),
    (
        "[[lights]]\ntype = \"spot\"\nposition = [0, 0, 0]\ndirection = [0, -1, 0]\n\
         intensity = [1, 1, 1]\ncone_angle = 60\nfalloff_angle = 180\n",
        "scene.toml:7: lights[0].falloff_angle must be < 180",
    ),
    // [[textures]]
    (
        "[[textures]]\nname = \"wood\"\ntype = \"checker\"\n\n[[textures]]\nname = \"tiles\"\n\
         type = \"checker\"\n\n[[textures]]\nname = \"wood\"\ntype = \"checker\"\n",
        "scene.toml:10: textures[2].name \"wood\" is already used by textures[0]",
    ),
    (
        "[[textures]]\nname = \"wood\"\ntype = \"image\"\n",
        "scene.toml:1: textures[0].path is required",
    ),
    (
        "[[textures]]\nname = \"wood\"\ntype = \"image\"\npath = \"\"\n",
        "scene.toml:4: textures[0].path must not be empty",
    ),
    (
        "[[textures]]\nname = \"wood\"\ntype = \"image\"\npath = [\"a.png\"]\n",
        "scene.toml:4: textures[0].path must be a string",
    ),
    (
        "[[textures]]\nname = \"wood\"\ntype = \"image\"\npath = \"a.png\"\nwrap = \"mirror\"\n",
        "scene.toml:5: textures[0].wrap: unknown wrap \"mirror\" (expected one of: repeat, clamp)",
    ),
    (
        "[[textures]]\nname = \"wood\"\ntype = \"image\"\npath = \"a.png\"\nfilter = \"cubic\"\n",
        "scene.toml:5: textures[0].filter: unknown filter \"cubic\" (expected one of: nearest, \
         bilinear, trilinear)",
    ),
    (
        "[[textures]]\nname = \"wood\"\ntype = \"image\"\npath = \"a.png\"\nscale = -2\n",
        "scene.toml:5: textures[0].scale must be > 0",
    ),
    (
        "[[textures]]\nname = \"wood\"\ntype = \"image\"\npath = \"a.png\"\neven = [1, 1, 1]\n",
        "scene.toml:5: textures[0].even: unknown field (expected one of: name, type, path, wrap, \
         filter, scale)",
    ),
    (
        "[[textures]]\nname = \"n\"\ntype = \"noise\"\n",
        "scene.toml:1: textures[0].kind is required",
    ),
    (
        "[[textures]]\nname = \"n\"\ntype = \"noise\"\nkind = \"simplex\"\n",
        "scene.toml:4: textures[0].kind: unknown kind \"simplex\" (expected one of: perlin, worley, \
         sin)",
    ),
    (
        "[[textures]]\nname = \"n\"\ntype = \"noise\"\nkind = \"perlin\"\nlow = [0, -1, 0]\n",
        "scene.toml:5: textures[0].low must be >= 0",
    ),
    (
        "[[textures]]\nname = \"n\"\ntype = \"noise\"\nkind = \"worley\"\nscale = 0\n",
        "scene.toml:5: textures[0].scale must be > 0",
    ),
    (
        "[[textures]]\nname = \"n\"\ntype = \"noise\"\nkind = \"sin\"\npath = \"a.png\"\n",
        "scene.toml:5: textures[0].path: unknown field (expected one of: name, type, kind, scale, \
         low, high)",
    ),
    (
        "[[textures]]\nname = \"x\"\ntype = \"x\"\n",
        "scene.toml:3: textures[0].type: unknown type \"x\" (expected one of: checker, image, \
         noise)",
    ),
    (
        "[[textures]]\nname = \"c\"\ntype = \"checker\"\nscale = 0\n",
        "scene.toml:4: textures[0].scale must be > 0",
    ),
    (
        "[[textures]]\nname = \"c\"\ntype = \"checker\"\nwrap = \"clamp\"\n",
        "scene.toml:4: textures[0].wrap: unknown field (expected one of: name, type, scale, \
         even, odd)",
    ),
    ("[[textures]]\ntype = \"checker\"\n", "scene.toml:1: textures[0].name is required"),
    // [[materials]]
    (
        "[[materials]]\nname = \"m\"\ntype = \"diffuse\"\nalbedo = \"foo\"\n",
        "scene.toml:4: materials[0].albedo: unknown texture \"foo\"",
    ),
    (
        "[[materials]]\nname = \"m\"\ntype = \"diffuse\"\nalbedo = 5\n",
        "scene.toml:4: materials[0].albedo must be an array of 3 numbers or a texture name",
    ),
    (
        "[[materials]]\nname = \"m\"\ntype = \"mirror\"\nreflectance = [-1, 0, 0]\n",
        "scene.toml:4: materials[0].reflectance must be >= 0",
    ),
    (
        "[[materials]]\nname = \"red\"\ntype = \"diffuse\"\n\n[[materials]]\nname = \"red\"\n\
         type = \"mirror\"\n",
        "scene.toml:6: materials[1].name \"red\" is already used by materials[0]",
    ),
    (
        "[[materials]]\nname = \"\"\ntype = \"diffuse\"\n",
        "scene.toml:2: materials[0].name must not be empty",
    ),
    (
        "[[materials]]\nname = 3\ntype = \"diffuse\"\n",
        "scene.toml:2: materials[0].name must be a string",
    ),
    (
        "[[materials]]\nname = \"gold\"\ntype = \"brass\"\n",
        "scene.toml:3: materials[0].type: unknown type \"brass\" (expected one of: diffuse, \
         mirror, dielectric, emissive, phong, metal, rough_dielectric)",
    ),
    // Scene format 1.1: metal and rough_dielectric.
    (
        "[[materials]]\nname = \"gold\"\ntype = \"metal\"\nroughness = 1.5\n",
        "scene.toml:4: materials[0].roughness must be in [0, 1]",
    ),
    (
        "[[materials]]\nname = \"gold\"\ntype = \"metal\"\nroughness = -0.1\n",
        "scene.toml:4: materials[0].roughness must be in [0, 1]",
    ),
    (
        "[[materials]]\nname = \"gold\"\ntype = \"metal\"\nior = 1.5\n",
        "scene.toml:4: materials[0].ior: unknown field (expected one of: name, type, reflectance, \
         roughness, normal_map)",
    ),
    (
        "[[materials]]\nname = \"gold\"\ntype = \"metal\"\nreflectance = \"brushed\"\n",
        "scene.toml:4: materials[0].reflectance: unknown texture \"brushed\"",
    ),
    (
        "[[materials]]\nname = \"ice\"\ntype = \"rough_dielectric\"\nior = 0\n",
        "scene.toml:4: materials[0].ior must be > 0",
    ),
    (
        "[[materials]]\nname = \"ice\"\ntype = \"rough_dielectric\"\nroughness = \"x\"\n",
        "scene.toml:4: materials[0].roughness must be a number",
    ),
    (
        "[[materials]]\nname = \"ice\"\ntype = \"rough_dielectric\"\nabsorption = [1, 1, 1]\n",
        "scene.toml:4: materials[0].absorption: unknown field (expected one of: name, type, ior, \
         roughness)",
    ),
    (
        "[[materials]]\nname = \"g\"\ntype = \"dielectric\"\nior = 0\n",
        "scene.toml:4: materials[0].ior must be > 0",
    ),
    (
        "[[materials]]\nname = \"lamp\"\ntype = \"emissive\"\n",
        "scene.toml:1: materials[0].radiance is required",
    ),
    (
        "[[materials]]\nname = \"p\"\ntype = \"phong\"\nexponent = -1\n",
        "scene.toml:4: materials[0].exponent must be >= 0 and <= 1e6",
    ),
    (
        "[[materials]]\nname = \"p\"\ntype = \"diffuse\"\nspecular = [1, 1, 1]\n",
        "scene.toml:4: materials[0].specular: unknown field (expected one of: name, type, albedo, \
         normal_map)",
    ),
    (
        "[[materials]]\nname = \"m\"\ntype = \"diffuse\"\nnormal_map = \"bumps\"\n",
        "scene.toml:4: materials[0].normal_map: unknown texture \"bumps\"",
    ),
    (
        "[[textures]]\nname = \"tiles\"\ntype = \"checker\"\n\n\
         [[materials]]\nname = \"m\"\ntype = \"phong\"\nnormal_map = \"tiles\"\n",
        "scene.toml:8: materials[0].normal_map: \"tiles\" is not an image texture",
    ),
    (
        "[[materials]]\nname = \"m\"\ntype = \"mirror\"\nnormal_map = 3\n",
        "scene.toml:4: materials[0].normal_map must be a string",
    ),
    (
        "[[materials]]\nname = \"g\"\ntype = \"dielectric\"\nnormal_map = \"bumps\"\n",
        "scene.toml:4: materials[0].normal_map: unknown field (expected one of: name, type, ior, \
         absorption)",
    ),
    // [[objects]]
    (
        with_m!(
            "[[objects]]\ntype = \"sphere\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\nradus = 1\n"
        ),
        "scene.toml:9: objects[0].radus: unknown field (expected one of: type, material, center, \
         radius)",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"sphere\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\nradius = 0\n"
        ),
        "scene.toml:9: objects[0].radius must be > 0",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"sphere\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\nradius = -2\n"
        ),
        "scene.toml:9: objects[0].radius must be > 0",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"sphere\"\nmaterial = \"m\"\ncenter = [0, \"a\", 0]\nradius = 1\n"
        ),
        "scene.toml:8: objects[0].center must be an array of 3 numbers",
    ),
    (
        with_m!("[[objects]]\ntype = \"sphere\"\nmaterial = \"m\"\nradius = 1\n"),
        "scene.toml:5: objects[0].center is required",
    ),
    (
        with_m!("[[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n"),
        "scene.toml:5: objects[0].material is required",
    ),
    (with_m!("[[objects]]\nmaterial = \"m\"\n"), "scene.toml:5: objects[0].type is required"),
    (
        with_m!(
            "[[objects]]\ntype = \"sphere\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\nradius = 1\n\n\
             [[objects]]\ntype = \"sphere\"\nmaterial = \"gold\"\ncenter = [0, 0, 0]\nradius = 1\n"
        ),
        "scene.toml:13: objects[1].material: unknown material \"gold\"",
    ),
    (
        with_m!("[[objects]]\ntype = \"cone\"\nmaterial = \"m\"\n"),
        "scene.toml:6: objects[0].type: unknown type \"cone\" (expected one of: sphere, plane, \
         triangle, quad, box, cylinder, torus, mesh, fractal)",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\npath = \"bunny.obj\"\nscale = 0\n"
        ),
        "scene.toml:9: objects[0].scale must be > 0",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\npath = \"a.obj\"\n\
             scale = [1, -1, 1]\n"
        ),
        "scene.toml:9: objects[0].scale must be > 0",
    ),
    (
        with_m!("[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\npath = \"\"\n"),
        "scene.toml:8: objects[0].path must not be empty",
    ),
    (
        with_m!("[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\n"),
        "scene.toml:5: objects[0].path is required",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\npath = \"a.obj\"\n\
             rotate_y = inf\n"
        ),
        "scene.toml:9: objects[0].rotate_y must be finite",
    ),
    (
        with_m!("[[objects]]\ntype = \"mesh\"\nmaterial = \"m\"\npath = \"a.obj\"\nsize = 1\n"),
        "scene.toml:9: objects[0].size: unknown field (expected one of: type, material, path, \
         translate, scale, rotate_y)",
    ),
    // Cylinder, torus and fractal.
    (
        with_m!(
            "[[objects]]\ntype = \"cylinder\"\nmaterial = \"m\"\nbase = [0, 0, 0]\nradius = 1\n"
        ),
        "scene.toml:5: objects[0].top is required",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"cylinder\"\nmaterial = \"m\"\nbase = [1, 2, 3]\n\
             top = [1, 2, 3]\nradius = 1\n"
        ),
        "scene.toml:9: objects[0].top must differ from base",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"cylinder\"\nmaterial = \"m\"\nbase = [0, 0, 0]\n\
             top = [0, 1, 0]\nradius = 0\n"
        ),
        "scene.toml:10: objects[0].radius must be > 0",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"cylinder\"\nmaterial = \"m\"\nbase = [0, 0, 0]\n\
             top = [0, 1, nan]\nradius = 1\n"
        ),
        "scene.toml:9: objects[0].top must be finite",
    ),
    (
        with_m!("[[objects]]\ntype = \"cylinder\"\nmaterial = \"m\"\nheight = 2\n"),
        "scene.toml:8: objects[0].height: unknown field (expected one of: type, material, base, \
         top, radius)",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"torus\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\n\
             axis = [0, 0, 0]\nmajor_radius = 2\nminor_radius = 1\n"
        ),
        "scene.toml:9: objects[0].axis must be non-zero",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"torus\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\n\
             axis = [0, 1, 0]\nmajor_radius = -2\nminor_radius = 1\n"
        ),
        "scene.toml:10: objects[0].major_radius must be > 0",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"torus\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\n\
             axis = [0, 1, 0]\nmajor_radius = inf\nminor_radius = 1\n"
        ),
        "scene.toml:10: objects[0].major_radius must be finite",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"torus\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\n\
             axis = [0, 1, 0]\nmajor_radius = 1\nminor_radius = 1\n"
        ),
        "scene.toml:11: objects[0].minor_radius must be < major_radius (horn and spindle tori \
         are not supported)",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"torus\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\n\
             axis = [0, 1, 0]\nmajor_radius = 1\n"
        ),
        "scene.toml:5: objects[0].minor_radius is required",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"fractal\"\nmaterial = \"m\"\nkind = \"mandelbulb\"\n\
             center = [0, 0, 0]\nscale = 1\n"
        ),
        "scene.toml:8: objects[0].kind: unknown kind \"mandelbulb\" (expected one of: menger)",
    ),
    (
        with_m!("[[objects]]\ntype = \"fractal\"\nmaterial = \"m\"\nscale = 1\n"),
        "scene.toml:5: objects[0].center is required",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"fractal\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\nscale = 0\n"
        ),
        "scene.toml:9: objects[0].scale must be > 0",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"fractal\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\n\
             scale = 1\niterations = 9\n"
        ),
        "scene.toml:10: objects[0].iterations must be <= 8",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"fractal\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\n\
             scale = 1\niterations = 2.5\n"
        ),
        "scene.toml:10: objects[0].iterations must be an integer",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"fractal\"\nmaterial = \"m\"\ncenter = [0, 0, 0]\n\
             scale = 1\npower = 8\n"
        ),
        "scene.toml:10: objects[0].power: unknown field (expected one of: type, material, kind, \
         center, scale, iterations)",
    ),
    (
        with_m!("[[objects]]\ntype = \"plane\"\nmaterial = \"m\"\nnormal = [0, 0, 0]\n"),
        "scene.toml:8: objects[0].normal must be non-zero",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"plane\"\nmaterial = \"m\"\nnormal = [0, 1, 0]\noffset = \"1\"\n"
        ),
        "scene.toml:9: objects[0].offset must be a number",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"triangle\"\nmaterial = \"m\"\nvertices = [[0, 0, 0], [1, 0, 0]]\n"
        ),
        "scene.toml:8: objects[0].vertices must be an array of 3 points, not 2",
    ),
    (
        with_m!("[[objects]]\ntype = \"triangle\"\nmaterial = \"m\"\nvertices = [0, 0, 0]\n"),
        "scene.toml:8: objects[0].vertices[0] must be an array of 3 numbers",
    ),
    (
        with_m!("[[objects]]\ntype = \"triangle\"\nmaterial = \"m\"\nvertices = \"abc\"\n"),
        "scene.toml:8: objects[0].vertices must be an array of 3 points",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"triangle\"\nmaterial = \"m\"\nvertices = [\n  [0, 0, 0],\n  \
             [1, 0],\n  [0, 1, 0],\n]\n"
        ),
        "scene.toml:10: objects[0].vertices[1] must be an array of 3 numbers",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"triangle\"\nmaterial = \"m\"\n\
             vertices = [[0, 0, 0], [1, 0, inf], [0, 1, 0]]\n"
        ),
        "scene.toml:8: objects[0].vertices[1] must be finite",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"quad\"\nmaterial = \"m\"\ncorner = [0, 0, 0]\nedge_u = [1, 0, 0]\n"
        ),
        "scene.toml:5: objects[0].edge_v is required",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"box\"\nmaterial = \"m\"\nmin = [0, 0, 0]\nmax = [1, 0, 1]\n"
        ),
        "scene.toml:9: objects[0].max must be > min on every axis",
    ),
    (
        with_m!(
            "[[objects]]\ntype = \"box\"\nmaterial = \"m\"\nmin = [0, 0, 0]\nmax = [-1, 1, 1]\n"
        ),
        "scene.toml:9: objects[0].max must be > min on every axis",
    ),
    (
        // Inline tables have no header: the entry's line is that of its `{`.
        "objects = [\n  { type = \"sphere\", material = \"m\", center = [0, 0, 0], radius = 0 },\n]\n\n\
         [[materials]]\nname = \"m\"\ntype = \"diffuse\"\n",
        "scene.toml:2: objects[0].radius must be > 0",
    ),
    (
        // A key after `[[materials]]` belongs to the material, whatever it was meant for.
        with_m!("objects = []\n"),
        "scene.toml:5: materials[0].objects: unknown field (expected one of: name, type, albedo, \
         normal_map)",
    ),
];

fn run(text: &str) -> String {
    match parse_str(text, Path::new("scene.toml")) {
        Ok(_) => "(parsed without error)".to_string(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn every_bad_scene_gives_its_exact_message() {
    assert!(CASES.len() >= 35, "only {} cases", CASES.len());
    let wrong: Vec<String> = CASES
        .iter()
        .enumerate()
        .filter_map(|(i, &(text, expected))| {
            let got = run(text);
            (got != expected)
                .then(|| format!("case {i}:\n{text}\n  expected: {expected}\n  got:      {got}"))
        })
        .collect();
    assert!(
        wrong.is_empty(),
        "{} of {} cases differ:\n\n{}",
        wrong.len(),
        CASES.len(),
        wrong.join("\n\n")
    );
}

#[test]
fn no_bad_scene_panics() {
    for (i, &(text, _)) in CASES.iter().enumerate() {
        let result = catch_unwind(AssertUnwindSafe(|| parse_str(text, Path::new("scene.toml"))));
        assert!(result.is_ok(), "case {i} panicked:\n{text}");
    }
}

/// A scene that uses every section and shape, the seed of the fuzz test below.
const VALID: &str = r#"[render]
width = 64
height = 48
integrator = "path"
samples = 4
background = [0.1, 0.1, 0.1]

[camera]
position = [0, 1, 4]
look_at = [0, 0.5, 0]
fov = 50

[[lights]]
type = "spot"
position = [0, 4, 0]
direction = [0, -1, 0]
intensity = [20, 20, 20]
cone_angle = 25

[[lights]]
type = "directional"
direction = [-1, -1, -1]
irradiance = [1, 1, 1]

[sky]
zenith = [0.2, 0.4, 0.9]
horizon = [1, 1, 1]

[[textures]]
name = "tiles"
type = "checker"
scale = 2

[[textures]]
name = "wood"
type = "image"
path = "textures/wood.png"
wrap = "clamp"
filter = "trilinear"
scale = 4

[[textures]]
name = "clouds"
type = "noise"
kind = "perlin"
scale = 3
low = [0, 0, 0.5]

[[materials]]
name = "floor"
type = "diffuse"
albedo = "tiles"

[[materials]]
name = "bumpy"
type = "phong"
albedo = "clouds"
normal_map = "wood"

[[materials]]
name = "glass"
type = "dielectric"
ior = 1.5

[[materials]]
name = "lamp"
type = "emissive"
radiance = [5, 5, 5]

[[objects]]
type = "plane"
normal = [0, 1, 0]
material = "floor"

[[objects]]
type = "sphere"
center = [0, 0.5, 0]
radius = 0.5
material = "glass"

[[objects]]
type = "triangle"
vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
material = "floor"

[[objects]]
type = "quad"
corner = [-1, 3, -1]
edge_u = [2, 0, 0]
edge_v = [0, 0, 2]
material = "lamp"

[[objects]]
type = "box"
min = [1, 0, 1]
max = [2, 1, 2]
material = "floor"

[[objects]]
type = "cylinder"
base = [-2, 0, 0]
top = [-2, 1, 0]
radius = 0.3
material = "floor"

[[objects]]
type = "torus"
center = [0, 1, -2]
axis = [0, 0, 1]
major_radius = 0.6
minor_radius = 0.2
material = "glass"

[[objects]]
type = "fractal"
kind = "menger"
center = [2, 0.5, -2]
scale = 0.5
iterations = 3
material = "floor"
"#;

/// xorshift64: deterministic, so a failing variant is the same on every run.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

#[test]
fn mutated_scenes_never_panic() {
    assert!(parse_str(VALID, Path::new("scene.toml")).is_ok(), "{}", run(VALID));
    let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
    let (mut accepted, mut refused) = (0, 0);
    for variant in 0..4000 {
        let mut bytes = VALID.as_bytes().to_vec();
        for _ in 0..1 + rng.below(4) {
            let at = rng.below(bytes.len());
            let len = (1 + rng.below(8)).min(bytes.len() - at);
            if rng.next().is_multiple_of(2) {
                bytes.drain(at..at + len);
            } else {
                let copy: Vec<u8> = bytes[at..at + len].to_vec();
                let to = rng.below(bytes.len() + 1);
                bytes.splice(to..to, copy);
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        match catch_unwind(AssertUnwindSafe(|| parse_str(&text, Path::new("scene.toml")))) {
            Ok(Ok(_)) => accepted += 1,
            Ok(Err(e)) => {
                assert!(e.line >= 1, "variant {variant}: error without a line: {e}\n{text}");
                refused += 1;
            }
            Err(_) => panic!("variant {variant} panicked:\n{text}"),
        }
    }
    // Both outcomes must occur, or the mutations are not exercising the parser.
    assert!(accepted > 0 && refused > 0, "accepted {accepted}, refused {refused}");
}

/// Image files are read when the scene is built: a missing or broken file names the scene
/// line of its `path` (or `sky.image`) and the path as written.
#[test]
fn unreadable_image_files_name_the_scene_line_and_the_path() {
    let build = |text: &str, file: &Path| -> String {
        let desc = parse_str(text, file).unwrap_or_else(|e| panic!("{e}"));
        match glint::Scene::build(&desc) {
            Ok(_) => "(built without error)".to_string(),
            Err(e) => e.to_string(),
        }
    };
    let missing = "[[textures]]\nname = \"tiles\"\ntype = \"checker\"\n\n[[textures]]\n\
                   name = \"wood\"\npath = \"wood.png\"\ntype = \"image\"\n";
    assert_eq!(
        build(missing, Path::new("scene.toml")),
        "scene.toml:7: textures[1].path: cannot read \"wood.png\": No such file or directory"
    );
    assert_eq!(
        build("[sky]\nimage = \"nosky.hdr\"\n", Path::new("scene.toml")),
        "scene.toml:2: sky.image: cannot read \"nosky.hdr\": No such file or directory"
    );

    // Paths are relative to the scene file's directory.
    let dir = std::env::temp_dir().join(format!("glint-bad-images-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("broken.png"), b"\x89PNG\r\n\x1a\n not really").unwrap();
    std::fs::write(dir.join("notes.png"), b"plain text").unwrap();
    std::fs::create_dir_all(dir.join("folder.png")).unwrap();
    let scene = dir.join("scene.toml");
    let image =
        |path: &str| format!("[[textures]]\nname = \"t\"\ntype = \"image\"\npath = \"{path}\"\n");
    let at = scene.display();
    let got = build(&image("broken.png"), &scene);
    assert!(
        got.starts_with(&format!("{at}:4: textures[0].path: cannot decode \"broken.png\": ")),
        "{got}"
    );
    let got = build(&image("notes.png"), &scene);
    assert!(
        got.starts_with(&format!("{at}:4: textures[0].path: cannot decode \"notes.png\": ")),
        "{got}"
    );
    let got = build(&image("folder.png"), &scene);
    assert!(
        got.starts_with(&format!("{at}:4: textures[0].path: cannot read \"folder.png\": ")),
        "{got}"
    );
    // A normal map is read like any image texture.
    let normal = "[[textures]]\nname = \"t\"\ntype = \"image\"\npath = \"gone.png\"\n\n\
                  [[materials]]\nname = \"m\"\ntype = \"diffuse\"\nnormal_map = \"t\"\n";
    assert_eq!(
        build(normal, &scene),
        format!("{at}:4: textures[0].path: cannot read \"gone.png\": No such file or directory")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
