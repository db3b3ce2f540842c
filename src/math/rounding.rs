//! Floor and ceiling without libm calls: on x86-64 without SSE4.1, `f32::floor` is a function
//! call, and the film, textures and envmap need several per sample.

/// floor(x). Exact for every finite x (beyond 2^23 every f32 is an integer); NaN stays NaN.
/// -0.0 and small negative integers' signs of zero are not preserved (floor(-0.0) = 0.0).
#[inline]
pub fn floor(x: f32) -> f32 {
    if x.abs() < 8_388_608.0 {
        let t = x as i32 as f32;
        if t > x { t - 1.0 } else { t }
    } else {
        x
    }
}

/// floor(x) as an integer; saturating for |x| beyond the i64 range, 0 for NaN.
#[inline]
pub fn floor_i64(x: f32) -> i64 {
    // With SSE4.1 (the default build) `floor` is one `roundss`: cheaper than fixing up the
    // truncation. The `as` cast saturates either way.
    #[cfg(target_feature = "sse4.1")]
    {
        x.floor() as i64
    }
    #[cfg(not(target_feature = "sse4.1"))]
    {
        let i = x as i64;
        // (i = i64::MIN only for x below the range, where the floor saturates to it too.)
        if (i as f32) > x { i.saturating_sub(1) } else { i }
    }
}

/// ceil(x) as an integer; saturating for |x| beyond the i64 range, 0 for NaN.
#[inline]
pub fn ceil_i64(x: f32) -> i64 {
    #[cfg(target_feature = "sse4.1")]
    {
        x.ceil() as i64
    }
    #[cfg(not(target_feature = "sse4.1"))]
    {
        let i = x as i64;
        if (i as f32) < x { i.saturating_add(1) } else { i }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agree_with_the_float_functions() {
        let xs = [
            -3.5f32,
            -3.0,
            -2.7,
            -0.2,
            -0.0,
            0.0,
            0.3,
            1.0,
            1.5,
            7.999_999,
            8_388_607.5,
            1e7,
            -1e7,
            3000.5,
            -1e-30,
            1e30,
            -1e30,
        ];
        for x in xs {
            assert_eq!(floor(x), x.floor(), "{x}");
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
            assert_eq!(ceil_i64(x), x.ceil() as i64, "{x}");
        }
        assert!(floor(f32::NAN).is_nan());
        assert_eq!(floor(f32::INFINITY), f32::INFINITY);
    }
}
