//! Mathematical constants of the distributions, each defined once.
//!
//! Constants that `std::f64::consts` has (π, e, ln 2, ln 10, 2/√π, …) are used from there;
//! this module holds the others. Every literal here was checked with mpmath at 50 digits
//! (`mp.dps = 50`): the value is the double nearest the true value, compared against both
//! neighbouring doubles (`math.nextafter`), and the true value is quoted to 25 digits
//! beside it. Two constants are not "the nearest double" by design, and say so:
//! [`LN_SQRT_2PI_NEXT_DOWN`] (one ulp below) and the split [`LN_2_HI`] (a truncation, exact
//! together with [`LN_2_LO`]).

/// ln √(2π) = ½ ln(2π) = 0.9189385332046727417803297…, correctly rounded
/// (0x3FED67F1C864BEB5).
pub const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_8;

/// The double one ulp below [`LN_SQRT_2PI`] (0x3FED67F1C864BEB4, 7.2e-17 below ln √(2π)
/// where the correctly rounded value is 3.9e-17 above).
///
/// The Stirling and Poisson terms of [`crate::stats::kernels`] (and through them every
/// finite-n Kolmogorov–Smirnov p-value) and the theta series of
/// [`crate::stats::kolmogorov`] were written, and their accuracy measured, with this
/// value; it is kept there so that their results stay bit for bit what they were.
/// Switching them to [`LN_SQRT_2PI`] moves some p-values of the built-in profiles by 1–14
/// ulp (a shift of 1.1e-16 in a logarithm, far inside every documented accuracy).
pub const LN_SQRT_2PI_NEXT_DOWN: f64 = LN_SQRT_2PI.next_down();

/// Euler's constant γ = 0.5772156649015328606065121…, correctly rounded
/// (0x3FE2788CFC6FB619); `std::f64::consts::EGAMMA` is not stable yet.
pub const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// π² = 9.869604401089358618834491…, correctly rounded (0x4023BD3CC9BE45DE). It equals
/// the rounded product `PI * PI` exactly, so the two are interchangeable wherever that
/// product is formed first.
pub const PI_SQ: f64 = 9.869_604_401_089_358;

/// The high part of fdlibm's split of ln 2: ln 2 truncated to 32 significant bits
/// (0x3FE62E42FEE00000), so that s·`LN_2_HI` is exact for integer |s| < 2^21.
pub const LN_2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000); // 6.93147180369123816490e-01

/// The low part of the split: ln 2 − [`LN_2_HI`] = 1.908214929270587816144e-10, correctly
/// rounded (0x3DEA39EF35793C76), so `LN_2_HI + LN_2_LO` carries ln 2 to ~2^-86.
pub const LN_2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76); // 1.90821492927058770002e-10

/// e − `std::f64::consts::E` = 1.445646891729250136554e-16, correctly rounded: the low
/// part of e as a double-double (E + E_LO carries e to ~2^-106).
pub const E_LO: f64 = 1.445_646_891_729_250_2e-16;

#[cfg(test)]
mod tests {
    use super::*;

    /// The relations the docs state, in double arithmetic (the values themselves were
    /// checked at 50 digits, see the module docs).
    #[test]
    fn relations() {
        assert_eq!(LN_SQRT_2PI_NEXT_DOWN.to_bits() + 1, LN_SQRT_2PI.to_bits());
        assert_eq!(PI_SQ, std::f64::consts::PI * std::f64::consts::PI);
        assert_eq!(LN_2_HI + LN_2_LO, std::f64::consts::LN_2);
        assert_eq!(LN_2_HI.to_bits() & ((1 << 21) - 1), 0);
        assert!(E_LO.abs() <= 0.5 * (std::f64::consts::E.next_up() - std::f64::consts::E));
    }
}
