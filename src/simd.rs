//! Loops compiled once per instruction set and run in the widest build the CPU has: the
//! compiler vectorises a plain loop over positions only as wide as the target features it may
//! use, and the release build targets every x86-64. The same arithmetic in every build (no
//! fused multiply-add is formed without being asked for), so results are the same bits.

/// Defines `$generic`, `$avx512` and `$avx2`, each running `$body` with those target features
/// (the last two `unsafe`: the caller must have detected them, [`dispatch`]); const generic
/// parameters and a return type pass through.
macro_rules! entries {
    (
        $body:ident $(<$(const $g:ident: $gt:ty),*>)? ($($arg:ident: $ty:ty),*) $(-> $ret:ty)?
        => $generic:ident, $avx512:ident, $avx2:ident
    ) => {
        fn $generic $(<$(const $g: $gt),*>)? ($($arg: $ty),*) $(-> $ret)? {
            $body $(::<$($g),*>)? ($($arg),*)
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f,avx512dq,avx2,fma")]
        unsafe fn $avx512 $(<$(const $g: $gt),*>)? ($($arg: $ty),*) $(-> $ret)? {
            $body $(::<$($g),*>)? ($($arg),*)
        }
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        unsafe fn $avx2 $(<$(const $g: $gt),*>)? ($($arg: $ty),*) $(-> $ret)? {
            $body $(::<$($g),*>)? ($($arg),*)
        }
    };
}

/// Calls the widest of the builds [`entries`] defined that this CPU runs.
macro_rules! dispatch {
    ($generic:path, $avx512:path, $avx2:path, $($arg:expr),*) => {{
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
        {
            // SAFETY: the features were just detected.
            return unsafe { $avx512($($arg),*) };
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the features were just detected.
            return unsafe { $avx2($($arg),*) };
        }
        $generic($($arg),*)
    }};
}

pub(crate) use {dispatch, entries};
