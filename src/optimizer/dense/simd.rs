//! 256-bit fused multiply-add versions of the dense kernels, chosen at run time.
//!
//! The portable kernels in `factor/` compile to SSE2 (two lanes, a separate
//! multiply and add). On a CPU with AVX2 and FMA these do four lanes in one
//! instruction. Measured on `large` (46 variables), interleaved runs of the
//! benchmark: `J'n` alone took the median from ~127 to ~120 us, all of them
//! (`J'n`, the sweep, the step, the factor updates, the Gram matrix) to ~111 us,
//! and a solve from 1.65 M to 1.20 M instructions. (Compiling the whole crate
//! with AVX2 + FMA gained 4%: LLVM neither fuses nor vectorises these loops
//! along their columns.)
//!
//! Store widths matter as much as the arithmetic: a 256-bit load of entries that
//! were just written by narrower or masked stores cannot be served from the
//! store buffer and waits for them. Every kernel here therefore writes whole
//! 256-bit lanes plus single entries for the last 0-3 (never LLVM's masked
//! tail), and the Givens rotations of a drop have a wide version too, since the
//! next `J'n` reads the rotated columns at once: ~111 -> ~102 us.
//!
//! This is the crate's second use of `unsafe` (after the counting allocator):
//! calling a `#[target_feature]` function and the `std::arch` loads it uses are
//! unsafe by definition. Each entry point checks the CPU features and the slice
//! lengths first, then touches only indices below those lengths. The
//! [`wide_twin!`] macro adds a third form, with no `std::arch` code at all:
//! a fixed-length portable kernel compiled again with the features enabled,
//! called after the same feature test.
//!
//! Every function returns `false` (or `None`), having done nothing, when the CPU
//! lacks the features or the vectors are too short to gain; the caller then runs
//! the portable kernel. Results differ from the portable kernels only by
//! rounding (fused products, another summation order).
#![allow(unsafe_code)]

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// `[vis] fn $twin<const N: usize>(args) -> R`: the portable fixed-length kernel
/// `$kernel::<N>` of `factor/`, run as compiled a second time with AVX2 and
/// FMA enabled when the CPU has them, and as it is otherwise.
///
/// The kernel's loops over arrays of length `N` then become 256-bit
/// operations: the same operations in the same order, four lanes at a time
/// instead of two, so the answers are the same to the bit (no product is
/// fused: Rust never contracts `a * b + c`). The kernel must be
/// `#[inline(always)]`, so that its body is compiled inside the twin with the
/// twin's features; a call costs one test of the cached CPU features.
macro_rules! wide_twin {
    ($(#[$doc:meta])* $vis:vis fn $twin:ident = $kernel:ident($($arg:ident: $ty:ty),*) $(-> $ret:ty)?) => {
        $(#[$doc])*
        #[inline(always)]
        #[allow(unsafe_code)]
        $vis fn $twin<const N: usize>($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            if $crate::optimizer::dense::simd::available() {
                #[target_feature(enable = "avx2,fma")]
                fn wide<const M: usize>($($arg: $ty),*) $(-> $ret)? {
                    $kernel::<M>($($arg),*)
                }
                // SAFETY: the CPU has AVX2 and FMA (tested just above), the
                // only requirement of a `target_feature` function.
                return unsafe { wide::<N>($($arg),*) };
            }
            $kernel::<N>($($arg),*)
        }
    };
}

/// Vectors shorter than this stay on the portable kernels (the 7-joint problems
/// measured no gain).
pub const MIN_LEN: usize = 16;

/// Whether vectors of `n` entries go to the 256-bit kernels: long enough, and
/// the CPU has them. Loops over many short calls test this once.
#[inline(always)]
pub fn worth(n: usize) -> bool {
    n >= MIN_LEN && available()
}

/// Whether this CPU runs the 256-bit kernels. The answer is cached here as
/// one flag: `std` caches each feature apart, and its two tests were about
/// 100 instructions of a `cisst7` cycle (one flag: 14.78k -> 14.66k).
#[inline]
pub(super) fn available() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    /// 0: not yet known, 1: absent, 2: present.
    static WIDE: AtomicU8 = AtomicU8::new(0);
    match WIDE.load(Ordering::Relaxed) {
        0 => {
            let wide = detect();
            WIDE.store(1 + u8::from(wide), Ordering::Relaxed);
            wide
        }
        known => known == 2,
    }
}

/// AVX2 and FMA, asked of the CPU.
#[cold]
fn detect() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

// Each entry point is an inlined length test in front of an out-of-line call,
// so that the short vectors of the 7-joint problems pay one compare and keep
// their inlined portable kernels (with the test and call inlined whole, a
// cisst7-traj cycle took 6% more instructions).

/// `out[c] = J[:, c]' x` for the `cols` columns of a column-major matrix `J` of
/// `ld` rows.
#[inline(always)]
pub fn gemv_t(j: &[f64], ld: usize, cols: usize, x: &[f64], out: &mut [f64]) -> bool {
    ld >= MIN_LEN && wide_gemv_t(j, ld, cols, x, out)
}

#[inline(never)]
fn wide_gemv_t(j: &[f64], ld: usize, cols: usize, x: &[f64], out: &mut [f64]) -> bool {
    if !available() {
        return false;
    }
    let (j, x, out) = (&j[..ld * cols], &x[..ld], &mut out[..cols]);
    #[cfg(target_arch = "x86_64")]
    // SAFETY: AVX2 and FMA are present (checked above); the slices have exactly
    // the lengths the kernel indexes.
    unsafe {
        gemv_t_avx2(j, ld, x, out)
    };
    true
}

/// `cols[t]' x` for four columns at least as long as `x`.
#[inline(always)]
pub fn dot4(cols: [&[f64]; 4], x: &[f64]) -> Option<[f64; 4]> {
    if x.len() < MIN_LEN {
        return None;
    }
    wide_dot4(cols, x)
}

#[inline(never)]
fn wide_dot4(cols: [&[f64]; 4], x: &[f64]) -> Option<[f64; 4]> {
    if !available() {
        return None;
    }
    let cols = cols.map(|c| &c[..x.len()]);
    #[cfg(target_arch = "x86_64")]
    // SAFETY: as in `gemv_t`; all five slices have the length of `x`.
    return Some(unsafe { dot4_avx2(cols, x) });
    #[cfg(not(target_arch = "x86_64"))]
    None
}

/// `a'b` over the common length.
#[inline(always)]
pub fn dot(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.len().min(b.len()) < MIN_LEN {
        return None;
    }
    wide_dot(a, b)
}

#[inline(never)]
fn wide_dot(a: &[f64], b: &[f64]) -> Option<f64> {
    if !available() {
        return None;
    }
    let n = a.len().min(b.len());
    #[cfg(target_arch = "x86_64")]
    // SAFETY: as in `gemv_t`; both slices are cut to `n`.
    return Some(unsafe { dot_avx2(&a[..n], &b[..n]) });
    #[cfg(not(target_arch = "x86_64"))]
    None
}

/// `y += alpha x` over the common length.
#[inline(always)]
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) -> bool {
    x.len().min(y.len()) >= MIN_LEN && wide_axpy(alpha, x, y)
}

#[inline(never)]
fn wide_axpy(alpha: f64, x: &[f64], y: &mut [f64]) -> bool {
    if !available() {
        return false;
    }
    let n = x.len().min(y.len());
    #[cfg(target_arch = "x86_64")]
    // SAFETY: as in `gemv_t`; both slices are cut to `n`.
    unsafe {
        axpy_avx2(alpha, &x[..n], &mut y[..n])
    };
    true
}

/// `y += a[0] x[0] + a[1] x[1] + a[2] x[2] + a[3] x[3]` for four vectors at least
/// as long as `y`.
#[inline(always)]
pub fn axpy4(a: [f64; 4], x: [&[f64]; 4], y: &mut [f64]) -> bool {
    y.len() >= MIN_LEN && wide_axpy4(a, x, y)
}

#[inline(never)]
fn wide_axpy4(a: [f64; 4], x: [&[f64]; 4], y: &mut [f64]) -> bool {
    if !available() {
        return false;
    }
    let x = x.map(|v| &v[..y.len()]);
    #[cfg(target_arch = "x86_64")]
    // SAFETY: as in `gemv_t`; the four vectors are cut to the length of `y`.
    unsafe {
        axpy4_avx2(a, x, y)
    };
    true
}

/// `load`'s copy of the rows (`load::copy_rows`) compiled with AVX2: LLVM
/// vectorises its loops by itself, and no product is fused, so the answers
/// are the same. Returns `false`, having done nothing, without AVX2 and FMA.
#[inline(never)]
pub fn copy_rows(
    t: &crate::optimizer::tableau::Tableau,
    me: usize,
    rows: (&mut [f64], usize),
    norms: &mut [f64],
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if available() {
        #[target_feature(enable = "avx2,fma")]
        fn wide(
            t: &crate::optimizer::tableau::Tableau,
            me: usize,
            r: (&mut [f64], usize),
            n: &mut [f64],
        ) {
            super::load::copy_rows(t, me, r, n);
        }
        // SAFETY: the CPU has AVX2 and FMA, the only requirement of `wide`.
        unsafe { wide(t, me, rows, norms) };
        return true;
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (t, me, rows, norms);
    false
}

/// The entry check's sum of squares (`validate::sum_of_squares`) compiled
/// with AVX2: the same operations in the same order, four lanes at once.
/// `None` without AVX2 and FMA.
#[inline(never)]
pub fn sum_of_squares(blocks: &[&[f64]]) -> Option<f64> {
    #[cfg(target_arch = "x86_64")]
    if available() {
        #[target_feature(enable = "avx2,fma")]
        fn wide(blocks: &[&[f64]]) -> f64 {
            crate::optimizer::validate::sum_of_squares(blocks)
        }
        // SAFETY: the CPU has AVX2 and FMA, the only requirement of `wide`.
        return Some(unsafe { wide(blocks) });
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = blocks;
    None
}

/// `out += sum_{c in cols} coef[c] m[:, c]` for a column-major `rows`-row `m`.
#[inline(always)]
pub fn gemv_cols(
    m: &[f64],
    rows: usize,
    cols: std::ops::Range<usize>,
    coef: &[f64],
    out: &mut [f64],
) -> bool {
    rows >= MIN_LEN && wide_gemv_cols(m, rows, cols, coef, out)
}

#[inline(never)]
fn wide_gemv_cols(
    m: &[f64],
    rows: usize,
    cols: std::ops::Range<usize>,
    coef: &[f64],
    out: &mut [f64],
) -> bool {
    if !available() {
        return false;
    }
    let out = &mut out[..rows];
    // Eight columns per pass over `out`, then the rest in one more pass:
    // `out` is loaded and stored once per eight products (`medium`, ten
    // columns: 51.5k -> 50.1k instructions per cycle against passes of
    // four columns and then single ones).
    let mut c = cols.start;
    // SAFETY: the CPU has AVX2 and FMA (checked above), `pass`'s requirement.
    unsafe {
        while c + 8 <= cols.end {
            pass::<8>(m, c, coef, out);
            c += 8;
        }
        match cols.end - c {
            1 => pass::<1>(m, c, coef, out),
            2 => pass::<2>(m, c, coef, out),
            3 => pass::<3>(m, c, coef, out),
            4 => pass::<4>(m, c, coef, out),
            5 => pass::<5>(m, c, coef, out),
            6 => pass::<6>(m, c, coef, out),
            7 => pass::<7>(m, c, coef, out),
            _ => {}
        }
    }
    true
}

/// `out += sum_t coef[c + t] m[:, c + t]` for `t < N`, in one pass over
/// `out`, for the column-major `m` of `out.len()` rows.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn pass<const N: usize>(m: &[f64], c: usize, coef: &[f64], out: &mut [f64]) {
    let rows = out.len();
    let a: [f64; N] = std::array::from_fn(|t| coef[c + t]);
    let x: [&[f64]; N] = std::array::from_fn(|t| &m[(c + t) * rows..(c + t + 1) * rows]);
    #[cfg(target_arch = "x86_64")]
    // SAFETY: AVX2 and FMA are present (the caller's promise); every column
    // is as long as `out`.
    unsafe {
        axpy_n_avx2::<N>(a, x, out)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (a, x, out);
}

/// `cols[:, c] += coef[c] w` for every column `c` of the column-major
/// `w.len() x coef.len()` matrix `cols`: the rank-one (Householder) update of a
/// working-set change.
#[inline(always)]
pub fn rank_one(cols: &mut [f64], w: &[f64], coef: &[f64]) -> bool {
    w.len() >= MIN_LEN && wide_rank_one(cols, w, coef)
}

#[inline(never)]
fn wide_rank_one(cols: &mut [f64], w: &[f64], coef: &[f64]) -> bool {
    if !available() {
        return false;
    }
    let n = w.len();
    let cols = &mut cols[..n * coef.len()];
    // Four columns per pass, so that each load of `w` serves four of them
    // (one column per pass, `large` took 954k instructions per cycle, now 933k).
    let mut blocks = cols.chunks_exact_mut(4 * n);
    let mut quads = coef.chunks_exact(4);
    for (block, a) in (&mut blocks).zip(&mut quads) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as in `gemv_t`; the block is four columns of `n` entries.
        unsafe {
            rank_one4_avx2([a[0], a[1], a[2], a[3]], w, block)
        };
    }
    let rest = blocks.into_remainder();
    for (col, &a) in rest.chunks_exact_mut(n).zip(quads.remainder()) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as in `gemv_t`; every column has the length of `w`.
        unsafe {
            axpy_avx2(a, w, col)
        };
    }
    true
}

/// `x, y <- c x + s y, -s x + c y` over the common length (a Givens rotation).
/// Written with the same store widths as the other kernels, so that the next
/// `J'n` reads the rotated columns straight from the store buffer.
#[inline(always)]
pub fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) -> bool {
    x.len().min(y.len()) >= MIN_LEN && wide_rotate(x, y, c, s)
}

#[inline(never)]
fn wide_rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) -> bool {
    if !available() {
        return false;
    }
    let n = x.len().min(y.len());
    #[cfg(target_arch = "x86_64")]
    // SAFETY: as in `gemv_t`; both slices are cut to `n`.
    unsafe {
        rotate_avx2(&mut x[..n], &mut y[..n], c, s)
    };
    true
}

/// Sum of the four lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn hsum(v: __m256d) -> f64 {
    let s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
    _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)))
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn gemv_t_avx2(j: &[f64], ld: usize, x: &[f64], out: &mut [f64]) {
    let col = |c: usize| &j[c * ld..(c + 1) * ld];
    let cols = out.len();
    let mut c = 0;
    while c + 4 <= cols {
        // SAFETY: four columns of length ld = x.len().
        let sums = unsafe { dot4_avx2([col(c), col(c + 1), col(c + 2), col(c + 3)], x) };
        out[c..c + 4].copy_from_slice(&sums);
        c += 4;
    }
    for (k, o) in out[c..].iter_mut().enumerate() {
        // SAFETY: both slices have length ld.
        *o = unsafe { dot_avx2(col(c + k), x) };
    }
}

/// `cols[t]' x` for four columns as long as `x`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn dot4_avx2(cols: [&[f64]; 4], x: &[f64]) -> [f64; 4] {
    let n = x.len();
    let split = n - n % 4;
    let xp = x.as_ptr();
    let cp = cols.map(|c| c.as_ptr());
    let mut acc = [_mm256_setzero_pd(); 4];
    let mut r = 0;
    while r < split {
        // SAFETY: r + 4 <= split <= n, the length of x and of every column.
        unsafe {
            let xv = _mm256_loadu_pd(xp.add(r));
            for (a, p) in acc.iter_mut().zip(cp) {
                *a = _mm256_fmadd_pd(_mm256_loadu_pd(p.add(r)), xv, *a);
            }
        }
        r += 4;
    }
    let mut out = [0.0; 4];
    // SAFETY: `out` has the four entries stored.
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), hsum4(acc)) };
    if split < n {
        for (o, col) in out.iter_mut().zip(cols) {
            let tail: f64 = col[split..n]
                .iter()
                .zip(&x[split..])
                .map(|(p, q)| p * q)
                .sum();
            *o += tail;
        }
    }
    out
}

/// The sums of the lanes of four vectors, as one vector: two horizontal
/// additions and one exchange of halves, where four [`hsum`]s take five
/// instructions each (`large` 933k -> 907k instructions per cycle).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn hsum4(v: [__m256d; 4]) -> __m256d {
    // [v0 0+1, v1 0+1, v0 2+3, v1 2+3] and the same for v2, v3.
    let (s01, s23) = (_mm256_hadd_pd(v[0], v[1]), _mm256_hadd_pd(v[2], v[3]));
    let low = _mm256_permute2f128_pd::<0x20>(s01, s23);
    let high = _mm256_permute2f128_pd::<0x31>(s01, s23);
    _mm256_add_pd(low, high)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn dot_avx2(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len();
    let split = n - n % 8;
    let (ap, bp) = (a.as_ptr(), b.as_ptr());
    let (mut s0, mut s1) = (_mm256_setzero_pd(), _mm256_setzero_pd());
    let mut r = 0;
    while r < split {
        // SAFETY: r + 8 <= split <= n = a.len() = b.len().
        unsafe {
            s0 = _mm256_fmadd_pd(_mm256_loadu_pd(ap.add(r)), _mm256_loadu_pd(bp.add(r)), s0);
            s1 = _mm256_fmadd_pd(
                _mm256_loadu_pd(ap.add(r + 4)),
                _mm256_loadu_pd(bp.add(r + 4)),
                s1,
            );
        }
        r += 8;
    }
    let tail: f64 = a[split..].iter().zip(&b[split..]).map(|(p, q)| p * q).sum();
    hsum(_mm256_add_pd(s0, s1)) + tail
}

/// `block[:, t] += a[t] w` for the four columns of `w.len()` entries of the
/// column-major `block`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn rank_one4_avx2(a: [f64; 4], w: &[f64], block: &mut [f64]) {
    let n = w.len();
    let block = &mut block[..4 * n];
    let split = n - n % 4;
    let av = a.map(|v| _mm256_set1_pd(v));
    let (wp, bp) = (w.as_ptr(), block.as_mut_ptr());
    let mut r = 0;
    while r < split {
        // SAFETY: r + 4 <= split <= n, and column t spans t n .. (t + 1) n.
        unsafe {
            let wv = _mm256_loadu_pd(wp.add(r));
            for (t, &at) in av.iter().enumerate() {
                let p = bp.add(t * n + r);
                _mm256_storeu_pd(p, _mm256_fmadd_pd(at, wv, _mm256_loadu_pd(p)));
            }
        }
        r += 4;
    }
    // One at a time, as in `axpy_avx2` (no masked store).
    for r in split..n {
        // SAFETY: r < n, as above.
        unsafe {
            let wv = _mm_load_sd(wp.add(r));
            for (t, &at) in a.iter().enumerate() {
                let p = bp.add(t * n + r);
                _mm_store_sd(p, _mm_fmadd_sd(_mm_set_sd(at), wv, _mm_load_sd(p)));
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn axpy_avx2(alpha: f64, x: &[f64], y: &mut [f64]) {
    let n = y.len();
    let split = n - n % 4;
    let av = _mm256_set1_pd(alpha);
    let (xp, yp) = (x.as_ptr(), y.as_mut_ptr());
    let mut r = 0;
    while r < split {
        // SAFETY: r + 4 <= split <= n = x.len() = y.len().
        unsafe {
            let v = _mm256_fmadd_pd(av, _mm256_loadu_pd(xp.add(r)), _mm256_loadu_pd(yp.add(r)));
            _mm256_storeu_pd(yp.add(r), v);
        }
        r += 4;
    }
    // The last 0-3 entries one at a time, through intrinsics: left to itself
    // LLVM writes them with a masked store, which a following load of the same
    // entries (the next back-substitution step) cannot take from the store
    // buffer; that stall was 40% of this kernel's time on `large`.
    for r in split..n {
        // SAFETY: r < n = x.len() = y.len().
        unsafe {
            let v = _mm_fmadd_sd(
                _mm_set_sd(alpha),
                _mm_load_sd(xp.add(r)),
                _mm_load_sd(yp.add(r)),
            );
            _mm_store_sd(yp.add(r), v);
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn rotate_avx2(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    let n = x.len();
    let split = n - n % 4;
    let (cv, sv) = (_mm256_set1_pd(c), _mm256_set1_pd(s));
    let (xp, yp) = (x.as_mut_ptr(), y.as_mut_ptr());
    let mut r = 0;
    while r < split {
        // SAFETY: r + 4 <= split <= n = x.len() = y.len().
        unsafe {
            let (p, q) = (_mm256_loadu_pd(xp.add(r)), _mm256_loadu_pd(yp.add(r)));
            _mm256_storeu_pd(xp.add(r), _mm256_fmadd_pd(cv, p, _mm256_mul_pd(sv, q)));
            _mm256_storeu_pd(yp.add(r), _mm256_fmsub_pd(cv, q, _mm256_mul_pd(sv, p)));
        }
        r += 4;
    }
    for r in split..n {
        // SAFETY: r < n.
        unsafe {
            let (p, q) = (_mm_load_sd(xp.add(r)), _mm_load_sd(yp.add(r)));
            let (cs, ss) = (_mm_set_sd(c), _mm_set_sd(s));
            _mm_store_sd(xp.add(r), _mm_fmadd_sd(cs, p, _mm_mul_sd(ss, q)));
            _mm_store_sd(yp.add(r), _mm_fmsub_sd(cs, q, _mm_mul_sd(ss, p)));
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn axpy4_avx2(a: [f64; 4], x: [&[f64]; 4], y: &mut [f64]) {
    // SAFETY: the caller's (`x[t]` at least as long as `y`).
    unsafe { axpy_n_avx2(a, x, y) }
}

/// `y += sum_t a[t] x[t]` for `N` vectors at least as long as `y`: `y` is
/// loaded and stored once for all `N` products.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn axpy_n_avx2<const N: usize>(a: [f64; N], x: [&[f64]; N], y: &mut [f64]) {
    let n = y.len();
    let split = n - n % 4;
    let av = a.map(|v| _mm256_set1_pd(v));
    let xp = x.map(|v| v.as_ptr());
    let yp = y.as_mut_ptr();
    let mut r = 0;
    while r < split {
        // SAFETY: r + 4 <= split <= n, the length of y and at most of every x[t].
        unsafe {
            let mut v = _mm256_loadu_pd(yp.add(r));
            for t in 0..N {
                v = _mm256_fmadd_pd(av[t], _mm256_loadu_pd(xp[t].add(r)), v);
            }
            _mm256_storeu_pd(yp.add(r), v);
        }
        r += 4;
    }
    // One at a time, as in `axpy_avx2` (no masked store).
    for r in split..n {
        // SAFETY: r < n, the length of y and at most of every x[t].
        unsafe {
            let mut v = _mm_load_sd(yp.add(r));
            for t in 0..N {
                v = _mm_fmadd_sd(_mm_set_sd(a[t]), _mm_load_sd(xp[t].add(r)), v);
            }
            _mm_store_sd(yp.add(r), v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(n: usize, seed: usize) -> Vec<f64> {
        (0..n)
            .map(|k| (((k + seed) * 7919 % 211) as f64) / 105.0 - 1.0)
            .collect()
    }

    fn naive_dot(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(p, q)| p * q).sum()
    }

    /// Every kernel agrees with the plain loop on lengths with every tail size,
    /// or declines (on a CPU without AVX2 and FMA, and below `MIN_LEN`).
    #[test]
    fn kernels_match_plain_loops_or_decline() {
        for n in [3, MIN_LEN - 1, MIN_LEN, 17, 18, 19, 23, 46] {
            let (a, b) = (data(n, 1), data(n, 2));
            match dot(&a, &b) {
                Some(v) => assert!((v - naive_dot(&a, &b)).abs() < 1e-12, "dot {n}"),
                None => assert!(n < MIN_LEN || !available()),
            }
            let mut y = data(n, 3);
            let mut want = y.clone();
            want.iter_mut().zip(&a).for_each(|(w, x)| *w += 0.7 * x);
            if axpy(0.7, &a, &mut y) {
                assert!(y.iter().zip(&want).all(|(p, q)| (p - q).abs() < 1e-12));
            }
            let cols = [data(n, 4), data(n, 5), data(n, 6), data(n, 7)];
            let refs = [&cols[0][..], &cols[1], &cols[2], &cols[3]];
            let coef = [0.5, -1.5, 2.0, 0.25];
            let mut y = data(n, 8);
            let mut want = y.clone();
            for (col, c) in cols.iter().zip(coef) {
                want.iter_mut().zip(col).for_each(|(w, x)| *w += c * x);
            }
            if axpy4(coef, refs, &mut y) {
                assert!(
                    y.iter().zip(&want).all(|(p, q)| (p - q).abs() < 1e-12),
                    "axpy4 {n}"
                );
            }
            if let Some(v) = dot4(refs, &b) {
                for (t, col) in cols.iter().enumerate() {
                    assert!((v[t] - naive_dot(col, &b)).abs() < 1e-12, "dot4 {n}");
                }
            }
            // gemv_cols over columns 1..1 + w: passes of eight columns and
            // a last pass of every width from none to seven.
            let m = data(n * 21, 10);
            let z = data(21, 11);
            for w in 0..=20 {
                let mut y = data(n, 12);
                let mut want = y.clone();
                for c in 1..1 + w {
                    want.iter_mut()
                        .zip(&m[c * n..(c + 1) * n])
                        .for_each(|(w, x)| *w += z[c] * x);
                }
                if gemv_cols(&m, n, 1..1 + w, &z, &mut y) {
                    let close = y.iter().zip(&want).all(|(p, q)| (p - q).abs() < 1e-12);
                    assert!(close, "gemv_cols {n} rows, {w} columns");
                }
            }
            // Seven columns: one pass of four, three single ones.
            let seven = [0.5, -1.5, 2.0, 0.25, -0.75, 1.25, 3.0];
            let mut cols = data(n * 7, 13);
            let mut want = cols.clone();
            for (c, w) in want.chunks_exact_mut(n).enumerate() {
                w.iter_mut().zip(&a).for_each(|(w, x)| *w += seven[c] * x);
            }
            if rank_one(&mut cols, &a, &seven) {
                let close = cols.iter().zip(&want).all(|(p, q)| (p - q).abs() < 1e-12);
                assert!(close, "rank one {n}");
            }
            let (mut x, mut y) = (data(n, 14), data(n, 15));
            let (c, sn) = (0.6, 0.8);
            let want: Vec<(f64, f64)> = x
                .iter()
                .zip(&y)
                .map(|(p, q)| (c * p + sn * q, -sn * p + c * q))
                .collect();
            if rotate(&mut x, &mut y, c, sn) {
                for ((p, q), (wp, wq)) in x.iter().zip(&y).zip(&want) {
                    assert!(
                        (p - wp).abs() < 1e-12 && (q - wq).abs() < 1e-12,
                        "rotate {n}"
                    );
                }
            }
            // n columns of n rows, then n - 3 of them.
            let j = data(n * n, 9);
            let mut out = vec![0.0; n];
            let cols = if n % 2 == 0 { n } else { n - 3 };
            if gemv_t(&j, n, cols, &b, &mut out) {
                for (c, o) in out[..cols].iter().enumerate() {
                    let want = naive_dot(&j[c * n..(c + 1) * n], &b);
                    assert!((o - want).abs() < 1e-12, "gemv_t {n} column {c}");
                }
            } else {
                assert!(n < MIN_LEN || !available());
            }
        }
    }

    #[test]
    fn this_machine_runs_the_wide_kernels_on_long_vectors() {
        // Where the features exist, the long-vector paths must be the ones taken.
        if available() {
            assert!(dot(&[1.0; MIN_LEN], &[2.0; MIN_LEN]) == Some(2.0 * MIN_LEN as f64));
        }
    }
}
