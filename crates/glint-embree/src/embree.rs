//! A small hand-written FFI to Embree 3 (Debian's `libembree-dev`, 3.13): a device, a scene
//! of one triangle mesh over shared vertex and index buffers, and the single-ray, 8-wide
//! and 16-wide queries. Only what the comparison needs; the declarations follow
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

/// `struct RTCRay8` (`N` = 8) and `struct RTCRay16` (`N` = 16): `N` rays as structure of
/// arrays. Aligned to 64 bytes, as `RTCRay16` is; `RTCRay8` asks for 32, and every field
/// offset is the same either way (each array is a multiple of 32 bytes).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct RayN<const N: usize> {
    pub org_x: [f32; N],
    pub org_y: [f32; N],
    pub org_z: [f32; N],
    pub tnear: [f32; N],
    pub dir_x: [f32; N],
    pub dir_y: [f32; N],
    pub dir_z: [f32; N],
    pub time: [f32; N],
    pub tfar: [f32; N],
    pub mask: [u32; N],
    pub id: [u32; N],
    pub flags: [u32; N],
}

impl<const N: usize> RayN<N> {
    /// Every lane zero, as the C API's users `memset` it.
    fn zeroed() -> RayN<N> {
        // SAFETY: every field is an array of `f32` or `u32`, for which all-zero bits are a
        // value (0.0 and 0).
        unsafe { std::mem::zeroed() }
    }
}

/// `struct RTCHit8` / `struct RTCHit16`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct HitN<const N: usize> {
    pub ng_x: [f32; N],
    pub ng_y: [f32; N],
    pub ng_z: [f32; N],
    pub u: [f32; N],
    pub v: [f32; N],
    pub prim_id: [u32; N],
    pub geom_id: [u32; N],
    pub inst_id: [[u32; N]; 1],
}

impl<const N: usize> HitN<N> {
    /// No hit in any lane, as a query must start (`geomID` and `instID` invalid).
    fn missed() -> HitN<N> {
        // SAFETY: as for `RayN::zeroed`: arrays of `f32` and `u32` only.
        let mut hit: HitN<N> = unsafe { std::mem::zeroed() };
        (hit.geom_id, hit.inst_id) = ([INVALID_ID; N], [[INVALID_ID; N]]);
        hit
    }
}

/// `struct RTCRayHit8` / `struct RTCRayHit16`.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct RayHitN<const N: usize> {
    pub ray: RayN<N>,
    pub hit: HitN<N>,
}

const _: () = {
    assert!(std::mem::size_of::<Context>() == 24);
    assert!(std::mem::size_of::<Ray>() == 48);
    assert!(std::mem::size_of::<Hit>() == 32);
    assert!(std::mem::size_of::<RayHit>() == 80);
    assert!(std::mem::size_of::<RayN<8>>() == 384);
    assert!(std::mem::size_of::<HitN<8>>() == 256);
    assert!(std::mem::size_of::<RayHitN<8>>() == 640);
    assert!(std::mem::size_of::<RayN<16>>() == 768);
    assert!(std::mem::size_of::<HitN<16>>() == 512);
    assert!(std::mem::size_of::<RayHitN<16>>() == 1280);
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
    fn rtcGetDeviceProperty(device: RtcDevice, property: c_uint) -> isize;
    // The packet queries take `RayHitN<8>` / `RayN<8>` and `RayHitN<16>` / `RayN<16>`;
    // declared untyped so that one generic function calls either.
    fn rtcIntersect8(valid: *const c_int, scene: RtcScene, context: *mut Context, rh: *mut c_void);
    fn rtcOccluded8(valid: *const c_int, scene: RtcScene, context: *mut Context, ray: *mut c_void);
    fn rtcIntersect16(valid: *const c_int, scene: RtcScene, context: *mut Context, rh: *mut c_void);
    fn rtcOccluded16(valid: *const c_int, scene: RtcScene, context: *mut Context, ray: *mut c_void);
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

    /// Whether this Embree library traces packets of `n` rays (8 or 16) natively on this
    /// CPU; where it does not, it splits them into narrower packets or single rays.
    pub fn native_packets(&self, n: usize) -> bool {
        // `RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED`, `..._RAY16_SUPPORTED`.
        let property = if n == 16 { 34 } else { 33 };
        // SAFETY: a live device; the property is one the header lists.
        unsafe { rtcGetDeviceProperty(self.0.as_ptr(), property) != 0 }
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

    /// Closest hits of a packet of up to `N` (8 or 16) coherent rays, through
    /// `rtcIntersect8` or `rtcIntersect16`: `(t, triangle)` per lane in use.
    #[inline]
    pub fn intersect_packet<const N: usize>(
        &self,
        rays: &Packet<N>,
        hits: &mut [Option<(f32, u32)>; N],
    ) {
        let () = Packet::<N>::WIDTH_OK;
        let mut rh = RayHitN { ray: rays.ray, hit: HitN::missed() };
        let valid = rays.valid_mask();
        let mut ctx = Context::new(true);
        let (v, sc, rh_ptr) = (valid.0.as_ptr(), self.scene.as_ptr(), (&raw mut rh).cast());
        // SAFETY: a committed scene; the packet and the valid mask are 64-byte aligned
        // (Embree loads them with aligned vector loads), of the width of the call.
        unsafe {
            match N {
                16 => rtcIntersect16(v, sc, &mut ctx, rh_ptr),
                _ => rtcIntersect8(v, sc, &mut ctx, rh_ptr),
            }
        }
        for (k, h) in hits.iter_mut().enumerate() {
            *h = (rays.valid[k] && rh.hit.geom_id[k] != INVALID_ID)
                .then_some((rh.ray.tfar[k], rh.hit.prim_id[k]));
        }
    }

    /// Occlusion of a packet of up to `N` (8 or 16) coherent rays, through `rtcOccluded8`
    /// or `rtcOccluded16`.
    #[inline]
    pub fn occluded_packet<const N: usize>(&self, rays: &Packet<N>) -> [bool; N] {
        let () = Packet::<N>::WIDTH_OK;
        let mut ray = rays.ray;
        let valid = rays.valid_mask();
        let mut ctx = Context::new(true);
        let (v, sc, ray_ptr) = (valid.0.as_ptr(), self.scene.as_ptr(), (&raw mut ray).cast());
        // SAFETY: as in `intersect_packet`.
        unsafe {
            match N {
                16 => rtcOccluded16(v, sc, &mut ctx, ray_ptr),
                _ => rtcOccluded8(v, sc, &mut ctx, ray_ptr),
            }
        }
        std::array::from_fn(|k| rays.valid[k] && ray.tfar[k] == f32::NEG_INFINITY)
    }
}

impl Drop for Scene {
    fn drop(&mut self) {
        // SAFETY: ours, released once.
        unsafe { rtcReleaseScene(self.scene.as_ptr()) }
    }
}

/// Up to `N` rays (8 or 16) in Embree's SoA layout, with the lanes in use.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Packet<const N: usize> {
    ray: RayN<N>,
    valid: [bool; N],
}

impl<const N: usize> Default for Packet<N> {
    fn default() -> Packet<N> {
        Packet { ray: RayN::zeroed(), valid: [false; N] }
    }
}

impl<const N: usize> Packet<N> {
    /// Embree's packet queries come in widths 4, 8 and 16; the comparison uses 8 and 16.
    const WIDTH_OK: () = assert!(N == 8 || N == 16, "Embree packets of 8 or 16 rays");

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
        self.valid = [false; N];
    }

    /// The lanes in use as Embree reads them: -1 or 0, aligned for its vector loads.
    fn valid_mask(&self) -> Valid<N> {
        Valid(self.valid.map(|v| if v { -1 } else { 0 }))
    }
}

#[repr(C, align(64))]
struct Valid<const N: usize>([c_int; N]);
