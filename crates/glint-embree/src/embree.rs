//! A small hand-written FFI to Embree 3 (Debian's `libembree-dev`, 3.13): a device, a scene
//! of one triangle mesh over shared vertex and index buffers, and the single-ray and
//! 8-wide queries. Only what the comparison needs; the declarations follow
//! `/usr/include/embree3/rtcore_*.h` (with `RTC_MAX_INSTANCE_LEVEL_COUNT 1` and
//! `RTC_MIN_WIDTH 0`, as Debian builds it).

use std::ffi::{CString, c_char, c_int, c_uint, c_void};
use std::ptr::NonNull;

type RtcDevice = *mut c_void;
type RtcScene = *mut c_void;
type RtcGeometry = *mut c_void;

const RTC_GEOMETRY_TYPE_TRIANGLE: c_uint = 0;
const RTC_BUFFER_TYPE_INDEX: c_uint = 0;
const RTC_BUFFER_TYPE_VERTEX: c_uint = 1;
const RTC_FORMAT_UINT3: c_uint = 0x5003;
const RTC_FORMAT_FLOAT3: c_uint = 0x9003;
const RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT: c_uint = 0;
const RTC_INTERSECT_CONTEXT_FLAG_COHERENT: c_uint = 1;
/// `RTC_INVALID_GEOMETRY_ID`: no hit.
pub const INVALID_ID: u32 = u32::MAX;

/// Embree's build quality (`enum RTCBuildQuality`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Quality {
    Low = 0,
    /// Embree's default.
    Medium = 1,
    /// With spatial splits.
    High = 2,
}

/// `struct RTCIntersectContext`.
#[repr(C)]
struct Context {
    flags: c_uint,
    filter: *const c_void,
    inst_id: [c_uint; 1],
}

impl Context {
    /// What `rtcInitIntersectContext` (an inline function of the header) sets.
    fn new(coherent: bool) -> Context {
        let flags = if coherent {
            RTC_INTERSECT_CONTEXT_FLAG_COHERENT
        } else {
            RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT
        };
        Context { flags, filter: std::ptr::null(), inst_id: [INVALID_ID] }
    }
}

/// `struct RTCRay`.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(16))]
pub struct Ray {
    pub org: [f32; 3],
    pub tnear: f32,
    pub dir: [f32; 3],
    pub time: f32,
    pub tfar: f32,
    pub mask: u32,
    pub id: u32,
    pub flags: u32,
}

/// `struct RTCHit`.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(16))]
pub struct Hit {
    pub ng: [f32; 3],
    pub u: f32,
    pub v: f32,
    pub prim_id: u32,
    pub geom_id: u32,
    pub inst_id: [u32; 1],
}

/// `struct RTCRayHit`.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub struct RayHit {
    pub ray: Ray,
    pub hit: Hit,
}

/// `struct RTCRay8`.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub struct Ray8 {
    pub org_x: [f32; 8],
    pub org_y: [f32; 8],
    pub org_z: [f32; 8],
    pub tnear: [f32; 8],
    pub dir_x: [f32; 8],
    pub dir_y: [f32; 8],
    pub dir_z: [f32; 8],
    pub time: [f32; 8],
    pub tfar: [f32; 8],
    pub mask: [u32; 8],
    pub id: [u32; 8],
    pub flags: [u32; 8],
}

/// `struct RTCHit8`.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub struct Hit8 {
    pub ng_x: [f32; 8],
    pub ng_y: [f32; 8],
    pub ng_z: [f32; 8],
    pub u: [f32; 8],
    pub v: [f32; 8],
    pub prim_id: [u32; 8],
    pub geom_id: [u32; 8],
    pub inst_id: [[u32; 8]; 1],
}

/// `struct RTCRayHit8`.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub struct RayHit8 {
    pub ray: Ray8,
    pub hit: Hit8,
}

const _: () = {
    assert!(std::mem::size_of::<Context>() == 24);
    assert!(std::mem::size_of::<Ray>() == 48);
    assert!(std::mem::size_of::<Hit>() == 32);
    assert!(std::mem::size_of::<RayHit>() == 80);
    assert!(std::mem::size_of::<Ray8>() == 384);
    assert!(std::mem::size_of::<Hit8>() == 256);
};

#[link(name = "embree3")]
unsafe extern "C" {
    fn rtcNewDevice(config: *const c_char) -> RtcDevice;
    fn rtcReleaseDevice(device: RtcDevice);
    fn rtcGetDeviceError(device: RtcDevice) -> c_int;
    fn rtcNewScene(device: RtcDevice) -> RtcScene;
    fn rtcReleaseScene(scene: RtcScene);
    fn rtcSetSceneBuildQuality(scene: RtcScene, quality: c_uint);
    fn rtcCommitScene(scene: RtcScene);
    fn rtcNewGeometry(device: RtcDevice, kind: c_uint) -> RtcGeometry;
    fn rtcReleaseGeometry(geometry: RtcGeometry);
    fn rtcSetGeometryBuildQuality(geometry: RtcGeometry, quality: c_uint);
    fn rtcSetSharedGeometryBuffer(
        geometry: RtcGeometry,
        kind: c_uint,
        slot: c_uint,
        format: c_uint,
        ptr: *const c_void,
        byte_offset: usize,
        byte_stride: usize,
        item_count: usize,
    );
    fn rtcCommitGeometry(geometry: RtcGeometry);
    fn rtcAttachGeometry(scene: RtcScene, geometry: RtcGeometry) -> c_uint;
    fn rtcIntersect1(scene: RtcScene, context: *mut Context, rayhit: *mut RayHit);
    fn rtcOccluded1(scene: RtcScene, context: *mut Context, ray: *mut Ray);
    fn rtcIntersect8(
        valid: *const c_int,
        scene: RtcScene,
        context: *mut Context,
        rayhit: *mut RayHit8,
    );
    fn rtcOccluded8(valid: *const c_int, scene: RtcScene, context: *mut Context, ray: *mut Ray8);
}

/// An Embree device: its thread pool and its error state.
pub struct Device(NonNull<c_void>);

// Embree devices and committed scenes are thread safe for queries (Embree's API
// documentation: "rtcIntersect1 ... can be called from multiple threads").
unsafe impl Send for Device {}
unsafe impl Sync for Device {}

impl Device {
    /// A device with `threads` build threads (`None`: Embree's default, every core).
    pub fn new(threads: Option<usize>) -> Result<Device, String> {
        let config = match threads {
            Some(n) => format!("threads={n},set_affinity=0"),
            None => String::new(),
        };
        let c = CString::new(config).map_err(|e| e.to_string())?;
        // SAFETY: a valid NUL-terminated string; a null device means failure.
        let d = unsafe { rtcNewDevice(c.as_ptr()) };
        NonNull::new(d).map(Device).ok_or_else(|| "rtcNewDevice failed".to_string())
    }

    fn check(&self, what: &str) -> Result<(), String> {
        // SAFETY: a live device.
        match unsafe { rtcGetDeviceError(self.0.as_ptr()) } {
            0 => Ok(()),
            e => Err(format!("Embree {what}: error {e}")),
        }
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: ours, released once; scenes hold their own reference.
        unsafe { rtcReleaseDevice(self.0.as_ptr()) }
    }
}

/// A committed scene of one triangle mesh. Owns the vertex and index buffers Embree was
/// given as shared buffers, so they live as long as the scene.
pub struct Scene {
    scene: NonNull<c_void>,
    _vertices: Vec<f32>,
    _indices: Vec<u32>,
}

unsafe impl Send for Scene {}
unsafe impl Sync for Scene {}

impl Scene {
    /// Builds the BVH over `positions` and the triangles `indices` (three per triangle,
    /// into `positions`) at `quality`. Embree builds on the device's threads.
    pub fn new(
        device: &Device,
        positions: &[[f32; 3]],
        indices: &[[u32; 3]],
        quality: Quality,
    ) -> Result<Scene, String> {
        if indices.iter().flatten().any(|&i| i as usize >= positions.len()) {
            return Err("a triangle names a vertex out of range".into());
        }
        // Embree reads vertices with 16-byte loads: pad the last one.
        let mut vertices: Vec<f32> = positions.iter().flatten().copied().collect();
        vertices.extend([0.0; 4]);
        let flat: Vec<u32> = indices.iter().flatten().copied().collect();
        let d = device.0.as_ptr();
        // SAFETY: the calls follow Embree's documented sequence; the buffers outlive the
        // scene (they are moved into it), their counts and strides are those given.
        unsafe {
            let scene = NonNull::new(rtcNewScene(d)).ok_or("rtcNewScene failed")?;
            rtcSetSceneBuildQuality(scene.as_ptr(), quality as c_uint);
            let geometry = rtcNewGeometry(d, RTC_GEOMETRY_TYPE_TRIANGLE);
            if geometry.is_null() {
                rtcReleaseScene(scene.as_ptr());
                return Err("rtcNewGeometry failed".into());
            }
            rtcSetGeometryBuildQuality(geometry, quality as c_uint);
            rtcSetSharedGeometryBuffer(
                geometry,
                RTC_BUFFER_TYPE_VERTEX,
                0,
                RTC_FORMAT_FLOAT3,
                vertices.as_ptr().cast(),
                0,
                12,
                positions.len(),
            );
            rtcSetSharedGeometryBuffer(
                geometry,
                RTC_BUFFER_TYPE_INDEX,
                0,
                RTC_FORMAT_UINT3,
                flat.as_ptr().cast(),
                0,
                12,
                indices.len(),
            );
            rtcCommitGeometry(geometry);
            rtcAttachGeometry(scene.as_ptr(), geometry);
            rtcReleaseGeometry(geometry);
            rtcCommitScene(scene.as_ptr());
            let scene = Scene { scene, _vertices: vertices, _indices: flat };
            device.check("scene build")?;
            Ok(scene)
        }
    }

    /// The closest hit: `(t, triangle index)`.
    #[inline]
    pub fn intersect(&self, o: [f32; 3], d: [f32; 3], t_max: f32) -> Option<(f32, u32)> {
        let mut rh = RayHit {
            ray: Ray { org: o, dir: d, tfar: t_max, mask: u32::MAX, ..Default::default() },
            hit: Hit { geom_id: INVALID_ID, inst_id: [INVALID_ID], ..Default::default() },
        };
        let mut ctx = Context::new(false);
        // SAFETY: a committed scene, valid structs.
        unsafe { rtcIntersect1(self.scene.as_ptr(), &mut ctx, &mut rh) };
        (rh.hit.geom_id != INVALID_ID).then_some((rh.ray.tfar, rh.hit.prim_id))
    }

    /// Whether anything lies on the ray within `(0, t_max)`.
    #[inline]
    pub fn occluded(&self, o: [f32; 3], d: [f32; 3], t_max: f32) -> bool {
        let mut ray = Ray { org: o, dir: d, tfar: t_max, mask: u32::MAX, ..Default::default() };
        let mut ctx = Context::new(false);
        // SAFETY: as above.
        unsafe { rtcOccluded1(self.scene.as_ptr(), &mut ctx, &mut ray) };
        ray.tfar == f32::NEG_INFINITY
    }

    /// Closest hits of a packet of up to 8 coherent rays (`valid[i]` false: lane unused).
    /// Fills `hits` with `(t, triangle)` per lane.
    #[inline]
    pub fn intersect8(&self, rays: &Packet8, hits: &mut [Option<(f32, u32)>; 8]) {
        let mut rh = RayHit8 { ray: rays.ray, hit: Hit8::default() };
        rh.hit.geom_id = [INVALID_ID; 8];
        let valid = rays.valid_mask();
        let mut ctx = Context::new(true);
        // SAFETY: 32-byte aligned packet and valid mask, as Embree requires.
        unsafe { rtcIntersect8(valid.0.as_ptr(), self.scene.as_ptr(), &mut ctx, &mut rh) };
        for (k, h) in hits.iter_mut().enumerate() {
            *h = (rays.valid[k] && rh.hit.geom_id[k] != INVALID_ID)
                .then_some((rh.ray.tfar[k], rh.hit.prim_id[k]));
        }
    }

    /// Occlusion of a packet of up to 8 coherent rays.
    #[inline]
    pub fn occluded8(&self, rays: &Packet8) -> [bool; 8] {
        let mut ray = rays.ray;
        let valid = rays.valid_mask();
        let mut ctx = Context::new(true);
        // SAFETY: as above.
        unsafe { rtcOccluded8(valid.0.as_ptr(), self.scene.as_ptr(), &mut ctx, &mut ray) };
        std::array::from_fn(|k| rays.valid[k] && ray.tfar[k] == f32::NEG_INFINITY)
    }
}

impl Drop for Scene {
    fn drop(&mut self) {
        // SAFETY: ours, released once.
        unsafe { rtcReleaseScene(self.scene.as_ptr()) }
    }
}

/// Up to 8 rays in Embree's SoA layout, with the lanes in use.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub struct Packet8 {
    ray: Ray8,
    valid: [bool; 8],
}

impl Packet8 {
    /// Sets lane `k` to the ray `o + t d`, `0 < t < t_max`.
    #[inline]
    pub fn set(&mut self, k: usize, o: [f32; 3], d: [f32; 3], t_max: f32) {
        let r = &mut self.ray;
        (r.org_x[k], r.org_y[k], r.org_z[k]) = (o[0], o[1], o[2]);
        (r.dir_x[k], r.dir_y[k], r.dir_z[k]) = (d[0], d[1], d[2]);
        (r.tnear[k], r.tfar[k], r.mask[k], r.time[k]) = (0.0, t_max, u32::MAX, 0.0);
        self.valid[k] = true;
    }

    pub fn clear(&mut self) {
        self.valid = [false; 8];
    }

    /// The lanes in use as Embree reads them: -1 or 0, 32-byte aligned (its packet
    /// queries load the mask with aligned AVX loads).
    fn valid_mask(&self) -> Valid8 {
        Valid8(self.valid.map(|v| if v { -1 } else { 0 }))
    }
}

#[repr(C, align(32))]
struct Valid8([c_int; 8]);
