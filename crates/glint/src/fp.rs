//! Floating-point environment of worker threads.

/// Sets flush-to-zero and denormals-are-zero (MXCSR bits 15 and 6, `| 0x8040`) on the
/// calling thread, as Embree asks of its callers: a denormal operand or result then costs
/// nothing instead of a microcode assist of ~100 cycles on Intel CPUs. Returns whether
/// it could (x86 and x86_64 with SSE; a no-op returning `false` elsewhere).
///
/// glint's own traversal produces no denormals on its hot paths (see
/// [`crate::accel::Bvh`]'s box test); this guards the rest (shading arithmetic on tiny
/// values). Results can differ only where a value would have been denormal, below
/// 1.2e-38. Meant for rayon's `start_handler`: `ThreadPoolBuilder::new()
/// .start_handler(|_| { glint::fp::enable_ftz_daz(); })`.
#[allow(deprecated)] // `_mm_setcsr`: deprecated for inline assembly, and exactly what is meant here.
pub fn enable_ftz_daz() -> bool {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        #[cfg(target_arch = "x86")]
        use std::arch::x86::{_mm_getcsr, _mm_setcsr};
        #[cfg(target_arch = "x86_64")]
        use std::arch::x86_64::{_mm_getcsr, _mm_setcsr};
        if std::arch::is_x86_feature_detected!("sse") {
            // SAFETY: SSE is present; only the FTZ and DAZ bits change, which affect no
            // memory and no other thread.
            unsafe {
                _mm_setcsr(_mm_getcsr() | 0x8040);
            }
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    #[test]
    fn denormals_flush_to_zero_after_the_call() {
        // On a thread of its own: the test harness's threads keep their mode.
        let flushed = std::thread::spawn(|| {
            if !super::enable_ftz_daz() {
                return None;
            }
            let tiny = std::hint::black_box(f32::MIN_POSITIVE);
            // Half the least normal is denormal: flushed to 0 under FTZ.
            Some(tiny * std::hint::black_box(0.5))
        })
        .join()
        .unwrap();
        if let Some(v) = flushed {
            assert_eq!(v, 0.0);
        }
        // This thread is untouched.
        let tiny = std::hint::black_box(f32::MIN_POSITIVE);
        assert!((tiny * std::hint::black_box(0.5)).is_subnormal());
    }
}
