//! Special functions for the distributions: ln Γ, the regularized incomplete gamma ratios
//! P(a, x) and Q(a, x) with their logarithms, erfc / erfcx, and accurate `ln(1 + x) − x`.
//!
//! Everything here is written for *relative* accuracy in both tails, because a p-value of
//! 1e-200 or 1 − 1e-20 must still be right. `statrs` is not used: measured against the
//! 60-digit references in `fixtures/reference/chi2_sf.csv` its upper incomplete gamma
//! (`gamma_ur`) is ~1e-10 relative at df = 10^6 and returns 1 − P for the upper tail of large
//! arguments (see `benches/chi2_accuracy.rs` for the figures).
//!
//! # Methods and regimes of the incomplete gamma ratios
//! With `a > 0`, `x ≥ 0`, `λ = x/a`, `η = sign(λ−1)·√(2(λ − 1 − ln λ))`:
//!
//! | regime | method | computes directly |
//! | --- | --- | --- |
//! | a ≥ 25 and \|η\| ≤ 1 (about 0.3 ≤ λ ≤ 2.3) | Temme's uniform asymptotic expansion, 10 terms in 1/a, each coefficient a 30-term power series in η | the smaller tail |
//! | x < a or x < 1.5 | power series of P (positive terms) | P; for a < 1 also Q by the alternating form Q = (1 − x^a/Γ(1+a)) + x^a/Γ(1+a)·Σ…  |
//! | otherwise | Legendre continued fraction of Q (modified Lentz) | Q |
//!
//! The other tail comes from the complement in log space (`ln(1 − e^l)`), and each regime is
//! arranged so that the directly computed tail is at most about 0.6 (the complement then loses
//! at most one bit). The prefactor `x^a e^{−x}/Γ(a+1)` is computed as
//! `exp(a·log1pmx((x−a)/a) − ½ ln(2πa) − stirling_error(a))` for a ≥ 10, so it has no
//! cancellation of large terms at large a; for a < 10 directly from `ln_gamma1p`.
//!
//! Measured on every row of `fixtures/reference/chi2_sf.csv` (221 rows, df 1 … 10^6;
//! `cargo bench --bench chi2_accuracy`, max relative error of sf and cdf over values
//! ≥ 1e-300, time for both tails on one core):
//!
//! | regime | rows | ours | ours without Temme | statrs 0.19 `gamma_ur`/`gamma_lr` |
//! | --- | --- | --- | --- | --- |
//! | Temme | 79 | 2.0e-13, 405 ns | 1.4e-13, 1209 ns | 1.1e-9, 2710 ns |
//! | series | 62 | 9.3e-14, 204 ns | (same) | 1.1e-13, 122 ns |
//! | continued fraction | 80 | 1.5e-13, 245 ns | (same) | 2.5e-13, 137 ns |
//!
//! The remaining error is the rounding of the exponent (a tail of 1e-300 is e^{−690.8}, and
//! ½ ulp(690) is already 5.7e-14). statrs is faster where its error is comparable, but gives
//! no logarithm of a tail below the double range and is 1e-9 off for large df, so one code
//! path is used throughout. The logarithms agree with the references to ~2e-16 relative far
//! below the double range.
//! The Temme coefficients come from `fixtures/scripts/temme_coefficients.py` (exact rationals), the
//! ln Γ Taylor coefficients and the erfcx grid from `fixtures/scripts/special_tables.py` (60 digits).

use crate::stats::consts::{EULER_GAMMA, LN_SQRT_2PI};
use std::f64::consts::{FRAC_2_SQRT_PI, PI};

// Kept at its old path for existing callers; the kernel lives in `kernels`.
pub use crate::stats::kernels::ln_one_minus_exp;

/// Relative tolerance at which series and continued fractions stop.
const TOL: f64 = 1e-17;

/// Taylor coefficients of ln Γ(1 + x) from x² on: (−1)^k ζ(k)/k, k = 2..=60
/// (fixtures/scripts/special_tables.py, 60-digit decimal arithmetic).
const LNGAMMA1P_TAYLOR: [f64; 59] = [
    0.8224670334241132,
    -0.40068563438653143,
    0.27058080842778454,
    -0.20738555102867398,
    0.1695571769974082,
    -0.1440498967688461,
    0.12550966952474304,
    -0.11133426586956469,
    0.1000994575127818,
    -0.09095401714582904,
    0.083353840546109,
    -0.0769325164113522,
    0.07143294629536133,
    -0.06666870588242046,
    0.06250095514121304,
    -0.058823978658684585,
    0.055555767627403614,
    -0.05263167937961666,
    0.05000004769810169,
    -0.047619070330142226,
    0.04545455629320467,
    -0.04347826605304026,
    0.04166666915034121,
    -0.04000000119214014,
    0.03846153903467518,
    -0.037037037312989324,
    0.035714285847333355,
    -0.034482758684919304,
    0.03333333336437758,
    -0.03225806453115042,
    0.03125000000727597,
    -0.030303030306558044,
    0.029411764707594344,
    -0.02857142857226011,
    0.027777777778181998,
    -0.027027027027223673,
    0.02631578947377995,
    -0.025641025641072283,
    0.025000000000022737,
    -0.024390243902450117,
    0.023809523809529224,
    -0.023255813953491015,
    0.02272727272727402,
    -0.022222222222222855,
    0.021739130434782917,
    -0.021276595744681003,
    0.02083333333333341,
    -0.02040816326530616,
    0.020000000000000018,
    -0.019607843137254912,
    0.019230769230769235,
    -0.01886792452830189,
    0.01851851851851852,
    -0.01818181818181818,
    0.017857142857142856,
    -0.017543859649122806,
    0.017241379310344827,
    -0.01694915254237288,
    0.016666666666666666,
];
/// exp(z²)·erfc(z) at z = i/8, i = 0..=32 (fixtures/scripts/special_tables.py, 60 digits).
const ERFCX_GRID: [f64; 33] = [
    1.0,
    0.8732218450821508,
    0.7703465477309968,
    0.6858572331012929,
    0.6156903441929259,
    0.5568138808733625,
    0.5069376502931449,
    0.464311583202669,
    0.427583576155807,
    0.3956980795529959,
    0.3678229164523611,
    0.3432958898621254,
    0.3215854164543175,
    0.30226120936348594,
    0.2849722347374364,
    0.2694299851646704,
    0.25539567631050575,
    0.24267036461265454,
    0.23108725873039188,
    0.22050569220490668,
    0.2108063640611436,
    0.201887554546017,
    0.1936620962790687,
    0.1860549346844711,
    0.17900115118138996,
    0.1724443521021736,
    0.16633534842682188,
    0.1606310681265444,
    0.1552936556088943,
    0.15028972247426936,
    0.14558972127503855,
    0.1411674197630518,
    0.13699945762506138,
];

/// Generated by fixtures/scripts/temme_coefficients.py 10 30: C_k(eta) = sum_n TEMME[k][n] eta^n.
const TEMME: [[f64; 30]; 10] = [
    [
        -0.3333333333333333,
        0.08333333333333333,
        -0.014814814814814815,
        0.0011574074074074073,
        0.0003527336860670194,
        -0.0001787551440329218,
        3.919263178522438e-05,
        -2.185448510679992e-06,
        -1.85406221071516e-06,
        8.296711340953087e-07,
        -1.7665952736826078e-07,
        6.707853543401498e-09,
        1.0261809784240309e-08,
        -4.382036018453353e-09,
        9.14769958223679e-10,
        -2.5514193994946248e-11,
        -5.830772132550426e-11,
        2.4361948020667415e-11,
        -5.0276692801141755e-12,
        1.1004392031956135e-13,
        3.371763262400985e-13,
        -1.392388722418162e-13,
        2.8534893807047445e-14,
        -5.139111834242572e-16,
        -1.9752288294349442e-15,
        8.099521156704561e-16,
        -1.6522531216398162e-16,
        2.5305430097478883e-18,
        1.1686939738559576e-17,
        -4.770037049820485e-18,
    ],
    [
        -0.001851851851851852,
        -0.003472222222222222,
        0.0026455026455026454,
        -0.0009902263374485596,
        0.00020576131687242798,
        -4.018775720164609e-07,
        -1.8098550334489977e-05,
        7.64916091608111e-06,
        -1.6120900894563446e-06,
        4.647127802807434e-09,
        1.378633446915721e-07,
        -5.752545603517705e-08,
        1.1951628599778148e-08,
        -1.7543241719747647e-11,
        -1.0091543710600413e-09,
        4.162792991842583e-10,
        -8.56390702649298e-11,
        6.067215101604758e-14,
        7.1624989648114856e-12,
        -2.933186643771437e-12,
        5.996696365683689e-13,
        -2.1671786527323313e-16,
        -4.978339972369262e-14,
        2.0291628823713425e-14,
        -4.13125571381061e-15,
        8.286516239883097e-19,
        3.4100308869333327e-16,
        -1.3854195302893971e-16,
        2.812346653228875e-17,
        -3.406444194143029e-21,
    ],
    [
        0.004133597883597883,
        -0.0026813271604938273,
        0.0007716049382716049,
        2.0093878600823047e-06,
        -0.0001073665322636516,
        5.2923448829120125e-05,
        -1.2760635188618728e-05,
        3.423578734096138e-08,
        1.3721957309062934e-06,
        -6.298992138380055e-07,
        1.4280614206064242e-07,
        -2.0477098421990866e-10,
        -1.409252991086752e-08,
        6.228974084922022e-09,
        -1.3670488396617114e-09,
        9.428356159014678e-13,
        1.2872252400089318e-10,
        -5.5645956134363323e-11,
        1.197593554636698e-11,
        -4.1689782251838634e-15,
        -1.0940640427884595e-12,
        4.662239946390136e-13,
        -9.905105763906907e-14,
        1.8931876768373515e-17,
        8.859221872591127e-15,
        -3.737820398046405e-15,
        7.868833639035156e-16,
        -9.000027395741211e-20,
        -6.928881229347671e-17,
        2.9020384270164786e-17,
    ],
    [
        0.0006494341563786008,
        0.00022947209362139917,
        -0.0004691894943952557,
        0.00026772063206283885,
        -7.561801671883977e-05,
        -2.396505113867297e-07,
        1.1082654115347302e-05,
        -5.6749528269915965e-06,
        1.4230900732435883e-06,
        -2.7861080291528143e-11,
        -1.6958404091930278e-07,
        8.099464905388083e-08,
        -1.9111168485973655e-08,
        2.3928620439808118e-12,
        2.0620131815488797e-09,
        -9.460496661855133e-10,
        2.1541049775774907e-10,
        -1.388823336813903e-14,
        -2.1894761681963938e-11,
        9.790998951171684e-12,
        -2.178219188018096e-12,
        6.208819573407901e-17,
        2.126978363279737e-13,
        -9.344688791517433e-14,
        2.045367122678285e-14,
        -2.58260790403495e-19,
        -1.9405297673344544e-15,
        8.415979290484816e-16,
        -1.8200430439538226e-16,
        1.0735443641247309e-21,
    ],
    [
        -0.0008618882909167117,
        0.0007840392217200666,
        -0.0002990724803031902,
        -1.4638452578843418e-06,
        6.641498215465122e-05,
        -3.968365047179435e-05,
        1.1375726970678419e-05,
        2.507497226237533e-10,
        -1.6954149536558305e-06,
        8.907507532205309e-07,
        -2.292934834000805e-07,
        2.956794137544049e-11,
        2.8865829742708783e-08,
        -1.4189739437803219e-08,
        3.4463580499464896e-09,
        -2.3024517174528067e-13,
        -3.9409233028046403e-10,
        1.86023389685045e-10,
        -4.356323005056618e-11,
        1.278600101629623e-15,
        4.67927502665792e-12,
        -2.149246470613483e-12,
        4.908815614809652e-13,
        -6.33859148489156e-18,
        -5.045332069080094e-14,
        2.2722958222901286e-14,
        -5.096082608472402e-15,
        3.0552097557171355e-20,
        5.069021676310552e-16,
        -2.249383695648181e-16,
    ],
    [
        -0.00033679855336635813,
        -6.972813758365857e-05,
        0.0002772753244959392,
        -0.00019932570516188847,
        6.797780477937208e-05,
        1.419062920643967e-07,
        -1.3594048189768693e-05,
        8.018470256334202e-06,
        -2.291481176508095e-06,
        -3.252473551298454e-10,
        3.4652846491085265e-07,
        -1.8447187191171344e-07,
        4.8240967037894184e-08,
        -1.7989466721743514e-14,
        -6.306194500013523e-09,
        3.162417628774568e-09,
        -7.840924253697429e-10,
        5.192679165254041e-15,
        9.358944242306784e-11,
        -4.513426216163278e-11,
        1.0799129993116828e-11,
        -3.661886712685252e-17,
        -1.210902069055155e-12,
        5.680743584990564e-13,
        -1.3249659916340829e-13,
        1.8987240764284076e-19,
        1.4193390236794701e-14,
        -6.523214701424697e-15,
        1.4925242636202885e-15,
        -8.800389458732369e-22,
    ],
    [
        0.0005313079364639922,
        -0.0005921664373536939,
        0.0002708782096718045,
        7.902353232660328e-07,
        -8.153969367561969e-05,
        5.61168275310625e-05,
        -1.8329116582843375e-05,
        -3.0796134506033047e-09,
        3.465155368803609e-06,
        -2.0291327396058603e-06,
        5.788792863149004e-07,
        2.338630673826657e-13,
        -8.828600746330484e-08,
        4.7435958880408125e-08,
        -1.2545415020710383e-08,
        8.649648858010293e-14,
        1.6846058979264062e-09,
        -8.575492823577594e-10,
        2.1598224929232125e-10,
        -7.613230520476153e-16,
        -2.6639822008536144e-11,
        1.3065700536611057e-11,
        -3.1799163902367977e-12,
        4.710976121367431e-18,
        3.6902800842763465e-13,
        -1.7612674046201426e-13,
        4.179066786051478e-14,
        -2.5344679379178804e-20,
        -4.632065942001605e-15,
        2.165145485964643e-15,
    ],
    [
        0.00034436760689237765,
        5.171790908260592e-05,
        -0.00033493161081142234,
        0.0002812695154763237,
        -0.00010976582244684731,
        -1.2741009095484485e-07,
        2.7744451511563645e-05,
        -1.8263488805711332e-05,
        5.7876949497350525e-06,
        4.93875893393627e-10,
        -1.0595367014026043e-06,
        6.166714376110408e-07,
        -1.7562973359060463e-07,
        -1.297447328701544e-12,
        2.695423606288966e-08,
        -1.4578352908731272e-08,
        3.887645959386175e-09,
        -3.881002251019412e-17,
        -5.327994173877286e-10,
        2.7437977643314844e-10,
        -6.995796092070568e-11,
        2.589986387486848e-17,
        8.856689099669639e-12,
        -4.403168815871311e-12,
        1.0865561947091654e-12,
        -2.0467988447416678e-19,
        -1.2969794421692939e-13,
        6.278922059147728e-14,
        -1.5112948371679396e-14,
        1.1708345473797399e-21,
    ],
    [
        -0.0006526239185953094,
        0.0008394987206720873,
        -0.000438297098541721,
        -6.969091458420552e-07,
        0.00016644846642067547,
        -0.00012783517679769218,
        4.629953263691304e-05,
        4.557909867922708e-09,
        -1.0595271125805195e-05,
        6.783342904865167e-06,
        -2.1075476666258803e-06,
        -1.7213731432817144e-11,
        3.773587741611098e-07,
        -2.1867506700122867e-07,
        6.220228804018927e-08,
        6.597703826733e-16,
        -9.590386497425686e-09,
        5.213214492280807e-09,
        -1.3991589583935709e-09,
        5.382058999060575e-16,
        1.9484714275467745e-10,
        -1.0127287556389682e-10,
        2.6077347197254926e-11,
        -5.090418699993299e-18,
        -3.3721464474854593e-12,
        1.6953089140808568e-12,
        -4.2316254586191543e-13,
        3.3823327480704694e-20,
        5.171393693611211e-14,
        -2.5337819883238846e-14,
    ],
    [
        -0.0005967612901927463,
        -7.204895416020011e-05,
        0.0006782308837667328,
        -0.0006401475260262758,
        0.00027750107634328704,
        1.819700838046515e-07,
        -8.479507117068503e-05,
        6.105192082501531e-05,
        -2.1073920183404862e-05,
        -8.858589014125599e-10,
        4.5284535953805374e-06,
        -2.8427815022504407e-06,
        8.708234177864641e-07,
        3.6886101871706966e-12,
        -1.534469519070206e-07,
        8.862466778790695e-08,
        -2.5184812301826817e-08,
        -1.0225912098215092e-14,
        3.896947075815478e-09,
        -2.1267304792235634e-09,
        5.737013552805138e-10,
        -1.8877498501697116e-19,
        -8.093153869465787e-11,
        4.23827232834492e-11,
        -1.1002224534207725e-11,
        2.3327607706802836e-19,
        1.4479903729175772e-12,
        -7.347967787383142e-13,
        1.8518691673758749e-13,
        -1.9887568468966824e-21,
    ],
];

/// `ln(1 + x) − x`, accurate to a few ulp relative for every x > −1 (NaN below −1, −∞ at −1).
///
/// Method: for |x| ≤ ½ the series in v = x/(2 + x),
/// `ln(1+x) − x = −x·v + 2 Σ_{j≥1} v^{2j+1}/(2j+1)` (no cancellation, |v| ≤ ⅓, ≤ 17 terms);
/// otherwise `ln_1p(x) − x`, where the two terms differ by at least a factor 2.
pub fn log1pmx(x: f64) -> f64 {
    if x.is_nan() || x < -1.0 {
        return f64::NAN;
    }
    if x.abs() <= 0.5 {
        let v = x / (2.0 + x);
        let v2 = v * v;
        let mut sum = 0.0;
        let mut p = 1.0;
        let mut j = 1.0;
        loop {
            let term = p / (2.0 * j + 1.0);
            sum += term;
            if term <= TOL * sum || j > 60.0 {
                break;
            }
            p *= v2;
            j += 1.0;
        }
        -x * v + 2.0 * v * v2 * sum
    } else {
        x.ln_1p() - x
    }
}

/// Taylor series of ln Γ(1 + x) for |x| ≤ ½ (60 terms; the last is below 1e-19).
fn ln_gamma1p_taylor(x: f64) -> f64 {
    let mut s = 0.0;
    for &c in LNGAMMA1P_TAYLOR.iter().rev() {
        s = s * x + c;
    }
    x * (-EULER_GAMMA + x * s)
}

/// ln Γ(1 + x) for x > −1, accurate relative to the result also near its zeros x = 0 and
/// x = 1 (where `ln_gamma(1.0 + x)` would lose the low bits of x).
///
/// Method: Taylor series `−γx + Σ (−1)^k ζ(k)/k x^k` for |x| ≤ ½; for −1 < x < −½,
/// `ln Γ(2 + x) − ln(1 + x)`; for ½ < x ≤ 3/2, `ln x + ln Γ(1 + (x − 1))`; beyond, [`ln_gamma`].
/// Measured against 60-digit values: ≤ 3 ulp relative on (−1, 3/2] (unit tests).
pub fn ln_gamma1p(x: f64) -> f64 {
    if x.is_nan() || x < -1.0 {
        return f64::NAN;
    }
    if x == -1.0 {
        return f64::INFINITY;
    }
    if x.abs() <= 0.5 {
        ln_gamma1p_taylor(x)
    } else if x < -0.5 {
        // 1 + x is exact here (Sterbenz).
        ln_gamma1p_taylor(1.0 + x) - x.ln_1p()
    } else if x <= 1.5 {
        x.ln() + ln_gamma1p_taylor(x - 1.0)
    } else {
        ln_gamma(1.0 + x)
    }
}

/// ln Γ(x) for x > 0 (+∞ at 0 and at +∞, NaN for x < 0 or NaN).
///
/// Method: below 2.5 the Taylor series of ln Γ(1 + y) around the nearest of 1 and 2 (so the
/// result is accurate relative to itself near the zeros at 1 and 2); on [2.5, 10) the
/// recurrence down to [1.5, 2.5] (an exact shift, one product of ≤ 8 factors); from 10 on
/// Stirling's series `(x − ½) ln x − x + ½ ln 2π + stirling_error(x)`.
/// Accuracy: ≤ 1e-15 relative (a few ulp) over (0, 1e300], measured in the unit tests against
/// 60-digit values.
pub fn ln_gamma(x: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 || x == f64::INFINITY {
        return f64::INFINITY;
    }
    if x < 0.5 {
        ln_gamma1p_taylor(x) - x.ln()
    } else if x <= 1.5 {
        ln_gamma1p_taylor(x - 1.0)
    } else if x <= 2.5 {
        let b = x - 2.0;
        b.ln_1p() + ln_gamma1p_taylor(b)
    } else if x < 10.0 {
        let mut y = x;
        let mut prod = 1.0;
        while y > 2.5 {
            y -= 1.0;
            prod *= y;
        }
        prod.ln() + ln_gamma(y)
    } else {
        (x - 0.5) * x.ln() - x + LN_SQRT_2PI + stirling_error(x)
    }
}

/// Stirling's error term `ln Γ(x) − [(x − ½) ln x − x + ½ ln 2π]` for x > 0 (equivalently
/// `ln Γ(x+1) − [(x + ½) ln x − x + ½ ln 2π]`).
///
/// Method: for x ≥ 10 the asymptotic series `Σ_{k=1}^{8} B_{2k} / (2k(2k−1) x^{2k−1})`
/// (truncation below 4e-17 absolute at x = 10, relative error a few ulp); below 10 the
/// difference of [`ln_gamma`] and the Stirling terms (absolute error ~1e-15, which is what
/// its callers need: it enters exponents).
pub fn stirling_error(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        return f64::NAN;
    }
    if x >= 10.0 {
        const C: [f64; 8] = [
            1.0 / 12.0,
            -1.0 / 360.0,
            1.0 / 1260.0,
            -1.0 / 1680.0,
            1.0 / 1188.0,
            -691.0 / 360_360.0,
            1.0 / 156.0,
            -3617.0 / 122_400.0,
        ];
        let r = 1.0 / x;
        let r2 = r * r;
        let mut s = 0.0;
        for &c in C.iter().rev() {
            s = s * r2 + c;
        }
        s * r
    } else {
        ln_gamma(x) - ((x - 0.5) * x.ln() - x + LN_SQRT_2PI)
    }
}

/// ln of the binomial coefficient C(n, k) (−∞ when k > n).
///
/// Method: the sum of `stirling_error(n) − stirling_error(k) − stirling_error(n−k)`,
/// `−½ ln(2π k(n−k)/n)`, `k ln(n/k)` and `−(n−k) ln(1 − k/n)`; every term is positive or small, so there is no
/// cancellation of the large terms n ln n. Absolute error ≲ 1e-15·max(1, ln C) for n < 2^53.
pub fn ln_binomial(n: u64, k: u64) -> f64 {
    if k > n {
        return f64::NEG_INFINITY;
    }
    let k = k.min(n - k);
    if k == 0 {
        return 0.0;
    }
    let (nf, kf) = (n as f64, k as f64);
    let mf = (n - k) as f64;
    stirling_error(nf)
        - stirling_error(kf)
        - stirling_error(mf)
        - 0.5 * (2.0 * PI * kf * (mf / nf)).ln()
        + kf * (nf / kf).ln()
        - mf * (-kf / nf).ln_1p()
}

/// `exp(x²)·erfc(x)` (the scaled complementary error function), accurate to a few ulp
/// relative for every x (+∞ below about −26.6).
///
/// Method: for 0 ≤ x < 4 a Taylor expansion around the nearest point of a grid of step 1/8
/// (values at 60 digits); the coefficients follow from the differential equation
/// `y′ = 2xy − 2/√π`, `(n+1) c_{n+1} = 2 x₀ c_n + 2 c_{n−1}`, which is stable forwards for
/// |h| ≤ 1/16 (≤ 14 terms). From 4 on the continued fraction
/// `1/√π · 1/(x + ½/(x + 1/(x + (3/2)/(x + …))))` (modified Lentz, ≤ 30 steps).
/// For x < 0, `2 exp(x²) − erfcx(−x)`.
pub fn erfcx(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        if x < -26.7 {
            return f64::INFINITY;
        }
        return 2.0 * exp_of_square(x) - erfcx(-x);
    }
    if x < 4.0 {
        let i = (x * 8.0).round();
        let z0 = i / 8.0;
        let h = x - z0;
        let mut c_prev = ERFCX_GRID[i as usize];
        let mut c = 2.0 * z0 * c_prev - FRAC_2_SQRT_PI;
        let mut sum = c_prev + c * h;
        let mut hn = h;
        for n in 1..40 {
            let c_next = (2.0 * z0 * c + 2.0 * c_prev) / (n as f64 + 1.0);
            hn *= h;
            let term = c_next * hn;
            sum += term;
            if term.abs() <= TOL * sum.abs() {
                break;
            }
            c_prev = c;
            c = c_next;
        }
        sum
    } else {
        // erfcx(x) = 1/√π · 1/K, K = x + (1/2)/(x + (2/2)/(x + (3/2)/(x + …))).
        let f = lentz(x, 500, |n| (n * 0.5, x));
        1.0 / (f * PI.sqrt())
    }
}

/// `exp(x²)` with x² split exactly into high and low parts (so the rounding of x² does not
/// cost x²·ε relative at large |x|).
fn exp_of_square(x: f64) -> f64 {
    let hi = x * x;
    let lo = x.mul_add(x, -hi);
    hi.exp() * (1.0 + lo)
}

/// ln erfc(x), finite for every finite x (erfc underflows from x ≈ 26.6 on).
pub fn ln_erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return erfc(x).ln();
    }
    let hi = x * x;
    let lo = x.mul_add(x, -hi);
    erfcx(x).ln() - hi - lo
}

/// erfc(x), accurate to a few ulp relative for every x (from [`erfcx`]; x² split exactly).
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x > 27.3 {
        return 0.0;
    }
    let hi = x * x;
    let lo = x.mul_add(x, -hi);
    erfcx(x) * (-hi).exp() * (1.0 - lo)
}

/// ln of the prefactor `x^a e^{−x} / Γ(a + 1)` (the Poisson probability of a when a is an
/// integer), without cancellation of large terms at large a.
pub fn ln_gamma_prefactor(a: f64, x: f64) -> f64 {
    if x == 0.0 {
        return f64::NEG_INFINITY;
    }
    if a < 10.0 {
        return a * x.ln() - x - ln_gamma1p(a);
    }
    let t = (x - a) / a;
    let body = if t.abs() <= 0.5 {
        a * log1pmx(t)
    } else {
        let r = x / a;
        let l = if r > 1e-300 { r.ln() } else { x.ln() - a.ln() };
        a * l - (x - a)
    };
    body - 0.5 * (2.0 * PI * a).ln() - stirling_error(a)
}

/// Which regime [`ln_gamma_pq`] uses for (a, x); public so the benchmark can report per regime.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GammaMethod {
    /// x = 0 or x = ∞: exact.
    Trivial,
    /// Temme's uniform asymptotic expansion.
    Temme,
    /// Power series of P (with the alternating form of Q for a < 1).
    Series,
    /// Continued fraction of Q.
    ContinuedFraction,
}

/// Smallest a for Temme's expansion: with 10 terms in 1/a the truncation there is below
/// 1e-16 relative (the term C_9(η)/a^9·e^{−aη²/2}/√(2πa) against Q); below it the series and
/// the continued fraction need at most a few hundred terms near λ = 1.
pub const TEMME_MIN_A: f64 = 25.0;
/// Largest |η| for Temme's expansion: the 30-term power series of each C_k(η) has radius of
/// convergence 2√π ≈ 3.5; at |η| = 1 its truncation is below 1e-17.
pub const TEMME_MAX_ETA: f64 = 1.0;

/// The regime used for (a, x); see the module table.
pub fn gamma_method(a: f64, x: f64) -> GammaMethod {
    if x == 0.0 || x == f64::INFINITY {
        GammaMethod::Trivial
    } else if a >= TEMME_MIN_A && temme_eta(a, x).abs() <= TEMME_MAX_ETA {
        GammaMethod::Temme
    } else if x < a || x < 1.5 {
        GammaMethod::Series
    } else {
        GammaMethod::ContinuedFraction
    }
}

/// η and log1pmx((x − a)/a) for Temme's expansion.
fn temme_eta(a: f64, x: f64) -> f64 {
    let t = (x - a) / a;
    if !(-0.9..=10.0).contains(&t) {
        return if t < 0.0 { -10.0 } else { 10.0 };
    }
    let e = (-2.0 * log1pmx(t)).sqrt();
    if t < 0.0 { -e } else { e }
}

/// (ln P(a, x), ln Q(a, x)): the logarithms of both regularized incomplete gamma ratios,
/// `P = γ(a, x)/Γ(a)`, `Q = Γ(a, x)/Γ(a)`, for a > 0 and x ≥ 0 (NaNs otherwise).
///
/// Each is finite wherever the true value is positive (far below the double range too),
/// with relative error of the value ≲ 1e-13 where it is ≥ 1e-300 (see the module docs for
/// the regimes and `stats::chi2` for the measured figures).
pub fn ln_gamma_pq(a: f64, x: f64) -> (f64, f64) {
    if a.is_nan() || x.is_nan() || a <= 0.0 || x < 0.0 || a == f64::INFINITY {
        return (f64::NAN, f64::NAN);
    }
    ln_gamma_pq_by(a, x, gamma_method(a, x))
}

/// (ln P, ln Q) by a given method, whatever the regime — for benchmarks and cross-checks
/// only: outside its regime a method may be slow (the series and the continued fraction
/// need O(√a) terms near x = a, up to 10^5) or inaccurate (Temme far from λ = 1 or at small
/// a). Use [`ln_gamma_pq`] for results.
pub fn ln_gamma_pq_by(a: f64, x: f64, method: GammaMethod) -> (f64, f64) {
    if a.is_nan() || x.is_nan() || a <= 0.0 || x < 0.0 || a == f64::INFINITY {
        return (f64::NAN, f64::NAN);
    }
    if x == 0.0 || x == f64::INFINITY {
        return ln_gamma_pq_trivial(x);
    }
    match method {
        GammaMethod::Trivial => ln_gamma_pq_trivial(x),
        GammaMethod::Temme => temme(a, x),
        GammaMethod::Series => {
            let ln_p = ln_p_series(a, x);
            if a < 1.0 && x <= 1.5 && ln_p > -std::f64::consts::LN_2 {
                // P > ½: Q directly (for a < 1 it can be tiny while x < a).
                (ln_p, q_small_a(a, x).ln())
            } else {
                (ln_p, ln_one_minus_exp(ln_p))
            }
        }
        GammaMethod::ContinuedFraction => {
            let ln_q = ln_q_cf(a, x);
            (ln_one_minus_exp(ln_q), ln_q)
        }
    }
}

fn ln_gamma_pq_trivial(x: f64) -> (f64, f64) {
    if x == 0.0 {
        (f64::NEG_INFINITY, 0.0)
    } else {
        (0.0, f64::NEG_INFINITY)
    }
}

/// Regularized lower incomplete gamma P(a, x) = γ(a, x)/Γ(a) (see [`ln_gamma_pq`]).
pub fn gamma_p(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).0.exp()
}

/// Regularized upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a) (see [`ln_gamma_pq`]).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).1.exp()
}

/// ln P(a, x) (see [`ln_gamma_pq`]).
pub fn ln_gamma_p(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).0
}

/// ln Q(a, x) (see [`ln_gamma_pq`]).
pub fn ln_gamma_q(a: f64, x: f64) -> f64 {
    ln_gamma_pq(a, x).1
}

/// ln P by the series `P = x^a e^{−x}/Γ(a+1) · Σ_{n≥0} x^n/((a+1)…(a+n))` (positive terms).
fn ln_p_series(a: f64, x: f64) -> f64 {
    let mut sum = 1.0;
    let mut term = 1.0;
    let mut n = 1.0;
    while n < 100_000.0 {
        term *= x / (a + n);
        sum += term;
        if term <= TOL * sum {
            break;
        }
        n += 1.0;
    }
    ln_gamma_prefactor(a, x) + sum.ln()
}

/// Q for a < 1 and x ≤ 1.5 without forming 1 − P:
/// `Q = u + v`, `u = 1 − x^a/Γ(1+a) = −expm1(a ln x − ln Γ(1+a))`,
/// `v = x^a/Γ(1+a) · a Σ_{n≥1} (−1)^{n+1} x^n/(n!(a+n))`.
fn q_small_a(a: f64, x: f64) -> f64 {
    let w = a * x.ln() - ln_gamma1p(a);
    let u = -w.exp_m1();
    let mut s = 0.0;
    let mut t = x; // (−1)^{n+1} x^n / n!
    let mut n = 1.0;
    loop {
        let term = t / (a + n);
        s += term;
        if term.abs() <= TOL * s.abs() || n > 200.0 {
            break;
        }
        n += 1.0;
        t *= -x / n;
    }
    let v = w.exp() * a * s;
    u + v
}

/// The continued fraction b₀ + a₁/(b₁ + a₂/(b₂ + …)) by the modified Lentz method, with
/// (aₙ, bₙ) = `term(n)` for n = 1, 2, …, until a step changes the value by ≤ 1e-16
/// relative or `max_terms` terms are used. Zero denominators are replaced by 1e-300
/// (Lentz's device), so a fraction that terminates exactly (bₙ + … = 0) does not divide
/// by zero.
fn lentz(b0: f64, max_terms: u32, mut term: impl FnMut(f64) -> (f64, f64)) -> f64 {
    let tiny = 1e-300;
    let mut f = if b0 == 0.0 { tiny } else { b0 };
    let mut c = f;
    let mut d = 0.0;
    for n in 1..max_terms {
        let (an, bn) = term(n as f64);
        d = bn + an * d;
        if d == 0.0 {
            d = tiny;
        }
        c = bn + an / c;
        if c == 0.0 {
            c = tiny;
        }
        d = 1.0 / d;
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() <= 1e-16 {
            break;
        }
    }
    f
}

/// ln Q by Legendre's continued fraction
/// `Q = x^a e^{−x}/Γ(a+1) · a / (x+1−a − 1(1−a)/(x+3−a − 2(2−a)/(x+5−a − …)))`
/// (modified Lentz; it terminates exactly for integer a).
fn ln_q_cf(a: f64, x: f64) -> f64 {
    let f = lentz(x + 1.0 - a, 100_000, |n| {
        (-n * (n - a), x + 2.0 * n + 1.0 - a)
    });
    ln_gamma_prefactor(a, x) + a.ln() - f.ln()
}

/// Temme: `Q = ½ erfc(η√(a/2)) + e^{−aη²/2}/√(2πa) · Σ_k C_k(η) a^{−k}` and
/// `P = ½ erfc(−η√(a/2)) − (same)`; the tail on the side of η is computed directly in the
/// scaled form `e^{−aη²/2}(½ erfcx(|z|) ± S/√(2πa))`, the other by complement.
fn temme(a: f64, x: f64) -> (f64, f64) {
    let t = (x - a) / a;
    let l1 = log1pmx(t);
    let y = -a * l1; // aη²/2
    let eta = {
        let e = (-2.0 * l1).sqrt();
        if t < 0.0 { -e } else { e }
    };
    let z = y.sqrt();
    let ra = 1.0 / a;
    let mut s = 0.0;
    for ck in TEMME.iter().rev() {
        let mut c = 0.0;
        for &coef in ck.iter().rev() {
            c = c * eta + coef;
        }
        s = s * ra + c;
    }
    let r = s / (2.0 * PI * a).sqrt();
    if t >= 0.0 {
        let ln_q = -y + (0.5 * erfcx(z) + r).ln();
        (ln_one_minus_exp(ln_q), ln_q)
    } else {
        let ln_p = -y + (0.5 * erfcx(z) - r).ln();
        (ln_p, ln_one_minus_exp(ln_p))
    }
}

#[cfg(test)]
#[allow(clippy::excessive_precision)] // reference values keep all their printed digits
mod tests {
    use super::*;

    /// A few ulp: these are elementary-function-level routines.
    const TOL: f64 = 4e-16;

    fn rel(a: f64, b: f64) -> f64 {
        if a == b { 0.0 } else { ((a - b) / b).abs() }
    }

    // Expected values: fixtures/scripts/chi2_extra_reference.py's `ln_gamma` (Stirling at z + 60 with
    // 25 Bernoulli terms, 150 digits) and fixtures/scripts/special_tables.py's `erfcx` (Maclaurin
    // series of erf, 60 digits); erfcx at 10 and 1000 from the asymptotic series in 60 digits
    // (64 and 8 terms, truncation below 1e-40); log1pmx from decimal ln at 60 digits.

    #[test]
    fn ln_gamma_values() {
        let cases = [
            (0.1, 2.25271265173420590201e+0),
            (0.5, 5.72364942924700087072e-1),
            (1.00000001, -5.77215653168851219004e-9),
            (1.5, -1.20782237635245222346e-1),
            (1.999999999, -4.22784369757332791191e-10),
            (2.5, 2.84682870472919159632e-1),
            (3.7, 1.42807232666538812920e+0),
            (9.9, 1.25771799042198796842e+1),
            (10.5, 1.39406252194037636332e+1),
            (100.25, 3.60284559637764234968e+2),
            (1000000.5, 1.28155114769027656421e+7),
            (1e15, 3.35387763949106689098e+16),
        ];
        for (x, want) in cases {
            let got = ln_gamma(x);
            assert!(
                rel(got, want) <= 2.0 * TOL,
                "ln_gamma({x}) = {got:e}, want {want:e}"
            );
        }
        let cases1p = [
            (1e-10, -5.77215664819286178297e-11),
            (-0.3, 2.60867246531666500841e-1),
            (0.7, -9.58076974070658737883e-2),
            (-0.9, 2.25271265173420619132e+0),
        ];
        for (x, want) in cases1p {
            let got = ln_gamma1p(x);
            assert!(
                rel(got, want) <= 2.0 * TOL,
                "ln_gamma1p({x}) = {got:e}, want {want:e}"
            );
        }
        assert!(ln_gamma(-1.0).is_nan() && ln_gamma(0.0) == f64::INFINITY);
    }

    #[test]
    fn erfcx_values() {
        let cases = [
            (0.0, 1.0),
            (0.3, 7.34599334567655149920e-1),
            (1.7, 2.91663297075343472527e-1),
            (3.99, 1.37324040914229704324e-1),
            (4.01, 1.36676367429949153696e-1),
            (10.0, 5.61409927438225858575e-2),
            (1000.0, 5.64189301453387654200e-4),
        ];
        for (x, want) in cases {
            let got = erfcx(x);
            assert!(
                rel(got, want) <= 2.0 * TOL,
                "erfcx({x}) = {got:e}, want {want:e}"
            );
        }
        // erfc(x) + erfc(−x) = 2 and the log form far out (erfc(30) = erfcx(30)·e^{−900}).
        assert!(rel(erfc(-0.3) + erfc(0.3), 2.0) <= TOL);
        assert!(rel(ln_erfc(30.0), erfcx(30.0).ln() - 900.0) <= TOL);
    }

    #[test]
    fn log1pmx_values() {
        let cases = [
            (1e-8, -4.99999996666666712589e-17),
            (-0.3, -5.66749439387323741545e-2),
            (0.5, -9.45348918918356180220e-2),
            (3.0, -1.61370563888010938117e+0),
            (-0.999, -5.90875527898213616476e+0),
        ];
        for (x, want) in cases {
            let got = log1pmx(x);
            assert!(
                rel(got, want) <= 2.0 * TOL,
                "log1pmx({x}) = {got:e}, want {want:e}"
            );
        }
    }

    #[test]
    fn binomial_coefficients() {
        // Exact integers: C(10, 3) = 120, C(60, 30) = 118264581564861424, C(1000, 1) = 1000.
        assert!(rel(ln_binomial(10, 3), 120f64.ln()) <= 4.0 * TOL);
        assert!(rel(ln_binomial(60, 30), 118_264_581_564_861_424f64.ln()) <= 4.0 * TOL);
        assert!(rel(ln_binomial(1000, 999), 1000f64.ln()) <= 4.0 * TOL);
        assert_eq!(ln_binomial(5, 0), 0.0);
        assert_eq!(ln_binomial(5, 6), f64::NEG_INFINITY);
    }

    #[test]
    fn gamma_identities() {
        // Q(1, x) = e^{−x} exactly; P(½, x) = erf(√x).
        // The tolerance grows with the exponent: a value e^{−l} computed through its
        // logarithm carries ~ulp(l) of relative error (here l = x, or ln(1/x) for P ≈ x).
        for x in [1e-300f64, 1e-5, 0.5, 1.0, 3.0, 40.0, 700.0] {
            let tol = 4.0 * TOL * (1.0 + x + x.ln().abs());
            assert!(rel(gamma_q(1.0, x), (-x).exp()) <= tol, "Q(1, {x})");
            assert!(rel(ln_gamma_q(1.0, x), -x) <= tol, "ln Q(1, {x})");
        }
        for x in [0.01f64, 0.7, 2.0, 20.0] {
            let tol = 8.0 * TOL * (1.0 + x);
            let (q, e) = (gamma_q(0.5, x), erfc(x.sqrt()));
            assert!(rel(q, e) <= tol, "Q(½, {x}) = {q:e}, erfc = {e:e}");
        }
        assert!(ln_gamma_pq(0.0, 1.0).0.is_nan() && ln_gamma_pq(1.0, -1.0).1.is_nan());
    }

    #[test]
    fn temme_agrees_with_series_and_fraction_at_the_switch() {
        // At a = TEMME_MIN_A both methods are valid near λ = 1; they must agree closely.
        for a in [TEMME_MIN_A, 40.0, 100.0] {
            for lam in [0.5, 0.9, 0.99, 1.0, 1.01, 1.1, 1.8] {
                let x = a * lam;
                let t = temme(a, x);
                let other = if x < a {
                    let lp = ln_p_series(a, x);
                    (lp, ln_one_minus_exp(lp))
                } else {
                    let lq = ln_q_cf(a, x);
                    (ln_one_minus_exp(lq), lq)
                };
                let (p, q) = (t.0.exp(), t.1.exp());
                assert!(rel(p, other.0.exp()) <= 2e-14, "P a = {a}, λ = {lam}");
                assert!(rel(q, other.1.exp()) <= 2e-14, "Q a = {a}, λ = {lam}");
            }
        }
    }
}
