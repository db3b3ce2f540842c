//! The CPU features this build was compiled to assume, checked against the CPU it runs on.
//!
//! `.cargo/config.toml` builds for AVX2 on x86-64. On a CPU without it, the first AVX
//! instruction would kill the process with SIGILL and no message; [`missing_features`] lets the
//! binary say so in one line instead. It reads CPUID itself: `is_x86_feature_detected!` answers
//! "yes" at compile time for every feature the build enables, without asking the CPU.

/// The features the build assumes that this CPU (or its operating system, for the AVX
/// registers) lacks, comma-separated; `None` when it has them all.
pub fn missing_features() -> Option<String> {
    #[cfg(target_arch = "x86_64")]
    {
        let missing: Vec<&str> = x86::required().into_iter().filter(|(_, has)| !has).map(|(n, _)| n).collect();
        (!missing.is_empty()).then(|| missing.join(", "))
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        None
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::{__cpuid, __cpuid_count, _xgetbv, CpuidResult};

    /// XCR0, the register state the operating system saves (bit 1: SSE, bit 2: AVX).
    ///
    /// # Safety
    /// The CPU must support XGETBV (CPUID.1:ECX.OSXSAVE).
    #[target_feature(enable = "xsave")]
    unsafe fn xcr0() -> u64 {
        // SAFETY: the caller checked that XGETBV exists.
        unsafe { _xgetbv(0) }
    }

    /// Each feature the build enables, and whether this CPU has it.
    pub fn required() -> Vec<(&'static str, bool)> {
        // Leaves 7 and 0x8000_0001 are read only when the maximum leaves (leaf 0 and
        // 0x8000_0000) include them.
        let (l1, max, max_ext) = (__cpuid(1), __cpuid(0).eax, __cpuid(0x8000_0000).eax);
        let none = CpuidResult { eax: 0, ebx: 0, ecx: 0, edx: 0 };
        let l7 = if max >= 7 { __cpuid_count(7, 0) } else { none };
        let ext = if max_ext >= 0x8000_0001 { __cpuid(0x8000_0001) } else { none };
        let bit = |reg: u32, b: u32| reg & (1 << b) != 0;
        // AVX needs the OS to save the YMM registers, not only the CPU to have them.
        // SAFETY: XGETBV is called only when CPUID reports OSXSAVE.
        let os_avx = bit(l1.ecx, 27) && unsafe { xcr0() } & 0b110 == 0b110;
        let all = [
            ("sse3", cfg!(target_feature = "sse3"), bit(l1.ecx, 0)),
            ("ssse3", cfg!(target_feature = "ssse3"), bit(l1.ecx, 9)),
            ("sse4.1", cfg!(target_feature = "sse4.1"), bit(l1.ecx, 19)),
            ("sse4.2", cfg!(target_feature = "sse4.2"), bit(l1.ecx, 20)),
            ("popcnt", cfg!(target_feature = "popcnt"), bit(l1.ecx, 23)),
            ("avx", cfg!(target_feature = "avx"), bit(l1.ecx, 28) && os_avx),
            ("avx2", cfg!(target_feature = "avx2"), bit(l7.ebx, 5) && os_avx),
            ("bmi1", cfg!(target_feature = "bmi1"), bit(l7.ebx, 3)),
            ("bmi2", cfg!(target_feature = "bmi2"), bit(l7.ebx, 8)),
            ("lzcnt", cfg!(target_feature = "lzcnt"), bit(ext.ecx, 5)),
            ("fma", cfg!(target_feature = "fma"), bit(l1.ecx, 12) && os_avx),
        ];
        all.into_iter().filter(|&(_, enabled, _)| enabled).map(|(name, _, has)| (name, has)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_machine_that_runs_the_tests_has_what_the_build_assumes() {
        // The tests themselves are built with the same flags, so reaching this line means the
        // CPU runs them; the check must agree, and report every enabled feature.
        assert_eq!(missing_features(), None);
        #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
        assert!(x86::required().iter().any(|&(name, has)| name == "avx2" && has));
    }
}
