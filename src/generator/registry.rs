//! The built-in generators, one row each ([`GENERATORS`]). The spec grammar, `rngharness
//! list`, the canonical spec, the documented period and the exact LCG checks all read the
//! rows, so adding a generator is its implementation and a row here.

use super::builtin::{BuiltIn, BuiltInSpec, DocumentedPeriod, LcgDef, Param, ParamKind};
use super::core::Generator;
use super::seed::Seed;
#[cfg(test)]
use super::seed::SeedSpace;
use super::{lcg128, lfib, modern, mt, mwc, xorshift};
use crate::Result;

/// Every built-in generator, in the order `rngharness list` shows them.
pub const GENERATORS: &[BuiltIn] = &[
    BuiltIn {
        name: "minstd",
        description: "Park–Miller Minimal Standard LCG[2^31-1, 16807, 0]; period 2^31-2",
        params: &[SEED],
        bits: Some(31),
        seed_bits: 64,
        period: None,
        lcg: Some(LcgDef::Fixed {
            m: (1 << 31) - 1,
            a: 16807,
            c: 0,
        }),
        equidistribution: None,
        build: lcg,
    },
    BuiltIn {
        name: "minstd2",
        description: "Park–Miller–Stockmeyer LCG[2^31-1, 48271, 0]; period 2^31-2",
        params: &[SEED],
        bits: Some(31),
        seed_bits: 64,
        period: None,
        lcg: Some(LcgDef::Fixed {
            m: (1 << 31) - 1,
            a: 48271,
            c: 0,
        }),
        equidistribution: None,
        build: lcg,
    },
    BuiltIn {
        name: "randu",
        description: "IBM RANDU LCG[2^31, 65539, 0]; period 2^29, triples on 15 planes (known bad)",
        params: &[SEED],
        bits: Some(31),
        seed_bits: 64,
        period: None,
        lcg: Some(LcgDef::Fixed {
            m: 1 << 31,
            a: 65539,
            c: 0,
        }),
        equidistribution: None,
        build: lcg,
    },
    BuiltIn {
        name: "ansic",
        description: "ANSI C example LCG[2^31, 1103515245, 12345]; full period 2^31",
        params: &[SEED],
        bits: Some(31),
        seed_bits: 64,
        period: None,
        lcg: Some(LcgDef::Fixed {
            m: 1 << 31,
            a: 1103515245,
            c: 12345,
        }),
        equidistribution: None,
        build: lcg,
    },
    BuiltIn {
        name: "lcg",
        description: "any LCG: lcg:m=M,a=A,c=C (m up to 2^64, exact 128-bit arithmetic)",
        params: &[
            Param {
                key: "m",
                meaning: "the modulus, 2 ≤ m ≤ 2^64",
                kind: ParamKind::Modulus,
                required: true,
            },
            Param {
                key: "a",
                meaning: "the multiplier, 0 < a < m",
                kind: ParamKind::Number,
                required: true,
            },
            Param {
                key: "c",
                meaning: "the increment, c < m (0 for a multiplicative generator)",
                kind: ParamKind::Number,
                required: true,
            },
            SEED,
        ],
        bits: None,
        seed_bits: 64,
        period: None,
        lcg: Some(LcgDef::Given),
        equidistribution: None,
        build: lcg,
    },
    BuiltIn {
        name: "mt19937",
        description: "Mersenne Twister MT19937, 32-bit words (rand_mt)",
        params: &[SEED],
        bits: Some(32),
        seed_bits: 32,
        period: Some(DocumentedPeriod {
            text: "2^19937 - 1",
            log2: 19937.0,
            source: "Matsumoto & Nishimura 1998: the characteristic polynomial is primitive",
        }),
        lcg: None,
        equidistribution: Some(623),
        build: |g, seed| {
            Ok(Box::new(mt::Mt19937::new(
                seed.within(g.generator().seed_bits, g.name())? as u32,
            )))
        },
    },
    BuiltIn {
        name: "mt19937-64",
        description: "Mersenne Twister MT19937-64, 64-bit words (rand_mt)",
        params: &[SEED],
        bits: Some(64),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^19937 - 1",
            log2: 19937.0,
            source: "Nishimura 2000: the characteristic polynomial is primitive",
        }),
        lcg: None,
        equidistribution: Some(311),
        build: |g, seed| {
            Ok(Box::new(mt::Mt19937_64::new(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "pcg32",
        description: "PCG32 XSH-RR 64/32 (rand_pcg); params seed, stream",
        params: &[
            SEED,
            Param {
                key: "stream",
                meaning: "the stream selector: the increment is 2·stream + 1 (default: the \
                          reference library's)",
                kind: ParamKind::Word,
                required: false,
            },
        ],
        bits: Some(32),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^64",
            log2: 64.0,
            source: "O'Neill 2014: the underlying 64-bit LCG has full period by Hull–Dobell",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            let stream = g
                .get("stream")
                .map_or(modern::PCG32_DEFAULT_STREAM, |s| s as u64);
            Ok(modern::boxed(modern::pcg32(
                seed.within(g.generator().seed_bits, g.name())?,
                stream,
            )))
        },
    },
    BuiltIn {
        name: "xoshiro256++",
        description: "xoshiro256++, 64-bit words (rand_xoshiro)",
        params: &[SEED],
        bits: Some(64),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^256 - 1",
            log2: 256.0,
            source: "Blackman & Vigna 2018: the linear engine has a primitive characteristic \
                     polynomial",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(modern::xoshiro256pp(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "splitmix64",
        description: "SplitMix64, 64-bit words (rand_xoshiro)",
        params: &[SEED],
        bits: Some(64),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^64",
            log2: 64.0,
            source: "Steele, Lea & Flood 2014: a Weyl sequence with an odd increment modulo 2^64",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(modern::splitmix64(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "xorshift32",
        description: "Marsaglia's xorshift32 (13, 17, 5), 32-bit words (known weak: linear)",
        params: &[SEED],
        bits: Some(32),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^32 - 1",
            log2: 32.0,
            source: "Marsaglia 2003: the shift triple gives a full-period linear map",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(xorshift::Xorshift32::new(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "xorshift64",
        description: "Marsaglia's xorshift64 (13, 7, 17), 64-bit words (known weak: linear)",
        params: &[SEED],
        bits: Some(64),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^64 - 1",
            log2: 64.0,
            source: "Marsaglia 2003: the shift triple gives a full-period linear map",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(xorshift::Xorshift64::new(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "xorshift128+",
        description: "Vigna's xorshift128+ (23, 18, 5), 64-bit words (known weak low bits)",
        params: &[SEED],
        bits: Some(64),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^128 - 1",
            log2: 128.0,
            source: "Vigna 2017: the underlying xorshift128 has a primitive characteristic \
                     polynomial",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(xorshift::Xorshift128Plus::new(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "xoroshiro128+",
        description: "xoroshiro128+ (24, 16, 37), 64-bit words (rand_xoshiro; known weak low bits)",
        params: &[SEED],
        bits: Some(64),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^128 - 1",
            log2: 128.0,
            source: "Blackman & Vigna 2021: the linear engine has a primitive characteristic \
                     polynomial",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(xorshift::xoroshiro128plus(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "lcg64prime",
        description: "LCG[2^64-59, 13891176665706064842, 0] (L'Ecuyer 1999's table); words are a \
                      bijection of the state (fails birthday64)",
        params: &[SEED],
        bits: Some(64),
        seed_bits: 64,
        period: None,
        lcg: Some(LcgDef::Fixed {
            m: (1 << 64) - 59,
            a: 13891176665706064842,
            c: 0,
        }),
        equidistribution: None,
        build: lcg,
    },
    BuiltIn {
        name: "lcg128hi",
        description: "128-bit LCG (PCG's multiplier and increment), its high 64 bits",
        params: &[SEED],
        bits: Some(64),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^128",
            log2: 128.0,
            source: "Hull–Dobell: the increment is odd and the multiplier ≡ 1 mod 4",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(lcg128::Lcg128High::new(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "lfib607",
        description: "additive lagged Fibonacci LFib(607, 273, +) mod 2^32 (known weak: \
                      three-term relation)",
        params: &[SEED],
        bits: Some(32),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^31 (2^607 - 1)",
            log2: 638.0,
            source: "Brent 1994: x^607 + x^273 + 1 is primitive and a starting word is odd",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(lfib::LaggedFibonacci::lfib607(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "lfib19937",
        description: "additive lagged Fibonacci LFib(19937, 9842, +) mod 2^32 (large lags)",
        params: &[SEED],
        bits: Some(32),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "2^31 (2^19937 - 1)",
            log2: 19968.0,
            source: "Brent 1994: x^19937 + x^9842 + 1 is primitive (Kumada et al. 2000) and a \
                     starting word is odd",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(lfib::LaggedFibonacci::lfib19937(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
    BuiltIn {
        name: "mwc64x",
        description: "Thomas's MWC64X: multiply-with-carry, A = 4294883355, output x xor c, \
                      32-bit words",
        params: &[SEED],
        bits: Some(32),
        seed_bits: 64,
        period: Some(DocumentedPeriod {
            text: "4294883355 * 2^31 - 1",
            log2: 62.999972,
            source: "Thomas 2011: p = A·2^32 − 1 and (p − 1)/2 are prime, so 2^32 has order \
                     (p − 1)/2 modulo p",
        }),
        lcg: None,
        equidistribution: None,
        build: |g, seed| {
            Ok(modern::boxed(mwc::Mwc64x::new(
                seed.within(g.generator().seed_bits, g.name())?,
            )))
        },
    },
];

/// The `seed=N` every built-in accepts.
const SEED: Param = Param {
    key: "seed",
    meaning: "the starting state (default: the run's seed)",
    kind: ParamKind::Seed,
    required: false,
};

/// The row named `name`.
pub fn find(name: &str) -> Option<&'static BuiltIn> {
    GENERATORS.iter().find(|g| g.name == name)
}

/// The constructor of every LCG row: the parameters validated at parse time, an exact seed
/// checked against them and a derived one reduced onto a longest orbit, then the fastest
/// exact reduction for the modulus.
fn lcg(g: &BuiltInSpec, seed: Seed) -> Result<Box<dyn Generator>> {
    let params = g
        .lcg_params()
        .expect("a row with `lcg: Some(_)` has its parameters resolved when parsed");
    let name = g.canonical();
    let s = match seed {
        Seed::Exact(s) => params.check_seed(s, &name)?,
        Seed::Derived(h) => params.reduce_seed(h),
    };
    Ok(params.build(s, name))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A spec for every row, with the required values an `lcg:` needs.
    fn every_row() -> Vec<BuiltInSpec> {
        GENERATORS
            .iter()
            .map(|g| {
                let values = g
                    .params
                    .iter()
                    .filter(|p| p.required)
                    .map(|p| (p.key, if p.key == "m" { 1 << 32 } else { 5 }))
                    .collect();
                BuiltInSpec::new(g, values).unwrap()
            })
            .collect()
    }

    #[test]
    fn rows_agree_with_what_they_build() {
        for spec in every_row() {
            let g = spec.generator();
            let rows = GENERATORS.iter().filter(|r| r.name == g.name).count();
            assert_eq!(rows, 1, "{} names one row", g.name);
            assert!(g.seedable(), "{}", g.name);
            assert!(g.params.iter().all(|p| !p.meaning.is_empty()), "{}", g.name);
            let built = spec.build(Seed::Derived(7)).unwrap();
            let bits = g.bits.or(spec.lcg_params().map(|p| p.bits()));
            assert_eq!(Some(built.bits()), bits, "{}", g.name);
            assert_eq!(built.lcg_params(), spec.lcg_params(), "{}", g.name);
            assert_eq!(built.name(), spec.canonical(), "{}", g.name);
        }
    }

    /// The seed space a row states is the one its constructor enforces: the largest seed
    /// it admits builds, the bound is refused, and a drawn common seed builds every row.
    #[test]
    fn seed_spaces_are_what_the_constructors_accept() {
        let specs = every_row();
        let spaces: Vec<_> = specs.iter().map(BuiltInSpec::seed_space).collect();
        for (spec, space) in specs.iter().zip(&spaces) {
            let name = spec.name();
            let last = (space.bound - 1) as u64;
            assert!(spec.build(Seed::Exact(last)).is_ok(), "{name}: {last}");
            if space.bound <= u64::MAX as u128 {
                let e = spec.build(Seed::Exact(space.bound as u64)).err();
                assert!(e.is_some(), "{name}: the bound {} is accepted", space.bound);
            }
            assert_eq!(spec.build(Seed::Exact(0)).is_err(), space.nonzero, "{name}");
        }
        assert_eq!(spaces[5].bound, 1 << 32, "mt19937 takes 32-bit seeds");
        for h in [0, 1, 2, u64::MAX, 0x8000_0000, 12345 << 33] {
            let s = SeedSpace::common(&spaces, h);
            assert!(spaces.iter().all(|sp| sp.admits(s)), "{h} → {s}");
            for spec in &specs {
                assert!(spec.build(Seed::Exact(s)).is_ok(), "{}: {s}", spec.name());
            }
        }
    }
}
