//! The Stirling-series error δ(n) for small integers, the table behind
//! [`super::stirlerr`].
//!
//! δ(n) = ln n! − (n + ½) ln n + n − ½ ln 2π for n = 1 … 30, computed with 50-digit decimal
//! arithmetic by an independent script and printed to 16 significant digits. Checked
//! with mpmath at 50 digits (`loggamma`): 17 of the 30 entries are the double nearest
//! δ(n), the other 13 are 1–2 ulp from it; the largest error is 4.0e-18 absolute
//! (3.1e-16 relative), below the rounding of the sums that δ enters. The entries are kept
//! as printed, so that every result built on them stays bit for bit the same.

/// δ(n) for n = 0 … 30; entry 0 is unused (n = 0 is handled by the callers).
#[allow(clippy::excessive_precision)]
pub(super) const STIRLERR: [f64; 31] = [
    0.0, // unused (n = 0 is handled separately)
    8.106_146_679_532_726e-2,
    4.134_069_595_540_929e-2,
    2.767_792_568_499_834e-2,
    2.079_067_210_376_509e-2,
    1.664_469_118_982_119e-2,
    1.387_612_882_307_075e-2,
    1.189_670_994_589_177e-2,
    1.041_126_526_197_21e-2,
    9.255_462_182_712_733e-3,
    8.330_563_433_362_871e-3,
    7.573_675_487_951_841e-3,
    6.942_840_107_209_53e-3,
    6.408_994_188_004_207e-3,
    5.951_370_112_758_848e-3,
    5.554_733_551_962_801e-3,
    5.207_655_919_609_64e-3,
    4.901_395_948_434_738e-3,
    4.629_153_749_334_029e-3,
    4.385_560_249_232_324e-3,
    4.166_319_691_996_922e-3,
    3.967_954_218_640_86e-3,
    3.787_618_068_444_435e-3,
    3.622_960_224_683_095e-3,
    3.472_021_382_978_767e-3,
    3.333_155_636_728_093e-3,
    3.204_970_228_055_038e-3,
    3.086_278_682_608_777e-3,
    2.976_063_983_550_409e-3,
    2.873_449_362_352_466e-3,
    2.777_674_929_752_694e-3,
];
