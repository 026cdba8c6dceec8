//! Contract: the lag-1 autocorrelation noise identification equals AllanTools'
//! `autocorr_noise_id` (α, d, ρ) on white, integrated and doubly integrated series, and
//! its failures are errors naming the parameter.

mod common;

use common::nbs14_1000;
use gyroalign_noise::NoiseError;
use gyroalign_noise::allan::{DataType, Taus, noise_id_lag1, oadev};

/// AllanTools 2024.6 `ci.autocorr_noise_id(x, af, data_type, dmin=0, dmax)` on series
/// built from the NBS14 1000-point data y: "wpm" = y, "wfm" = cumsum(y − 0.5),
/// "rwfm" = cumsum(cumsum(y − 0.5)); rows are (series, data type, dmax, af, alpha_int,
/// d, alpha, rho).
/// (series, data type, dmax, af, alpha, d, alpha estimate, rho).
type NoiseIdRow = (&'static str, DataType, u32, usize, i32, u32, f64, f64);

#[rustfmt::skip]
const ALLANTOOLS_NOISE_ID: [NoiseIdRow; 72] = [
    ("wpm", DataType::Phase, 2, 1, 2, 0, 2.055974805742119, -0.027987402871059705),
    ("wpm", DataType::Phase, 2, 2, 2, 0, 1.9893144085183945, 0.005342795740802787),
    ("wpm", DataType::Phase, 2, 4, 2, 0, 1.7528875875077206, 0.12355620624613967),
    ("wpm", DataType::Phase, 2, 8, 2, 0, 1.763806561818435, 0.1180967190907825),
    ("wpm", DataType::Phase, 2, 16, 2, 0, 2.0532885438457367, -0.02664427192286837),
    ("wpm", DataType::Phase, 2, 32, 2, 0, 1.84511265296844, 0.07744367351577998),
    ("wpm", DataType::Phase, 3, 1, 2, 0, 2.055974805742119, -0.027987402871059705),
    ("wpm", DataType::Phase, 3, 2, 2, 0, 1.9893144085183945, 0.005342795740802787),
    ("wpm", DataType::Phase, 3, 4, 2, 0, 1.7528875875077206, 0.12355620624613967),
    ("wpm", DataType::Phase, 3, 8, 2, 0, 1.763806561818435, 0.1180967190907825),
    ("wpm", DataType::Phase, 3, 16, 2, 0, 2.0532885438457367, -0.02664427192286837),
    ("wpm", DataType::Phase, 3, 32, 2, 0, 1.84511265296844, 0.07744367351577998),
    ("wpm", DataType::Rate, 2, 1, 0, 0, 0.05485581578247463, -0.027427907891237314),
    ("wpm", DataType::Rate, 2, 2, 0, 0, 0.05852211236692698, -0.02926105618346349),
    ("wpm", DataType::Rate, 2, 4, 0, 0, 0.10668100217654215, -0.053340501088271076),
    ("wpm", DataType::Rate, 2, 8, 0, 0, 0.3982492729374712, -0.1991246364687356),
    ("wpm", DataType::Rate, 2, 16, 0, 0, -0.30399204872661506, 0.15199602436330753),
    ("wpm", DataType::Rate, 2, 32, 0, 0, 0.1100194933332117, -0.05500974666660585),
    ("wpm", DataType::Rate, 3, 1, 0, 0, 0.05485581578247463, -0.027427907891237314),
    ("wpm", DataType::Rate, 3, 2, 0, 0, 0.05852211236692698, -0.02926105618346349),
    ("wpm", DataType::Rate, 3, 4, 0, 0, 0.10668100217654215, -0.053340501088271076),
    ("wpm", DataType::Rate, 3, 8, 0, 0, 0.3982492729374712, -0.1991246364687356),
    ("wpm", DataType::Rate, 3, 16, 0, 0, -0.30399204872661506, 0.15199602436330753),
    ("wpm", DataType::Rate, 3, 32, 0, 0, 0.1100194933332117, -0.05500974666660585),
    ("wfm", DataType::Phase, 2, 1, 0, 1, 0.05418100212428967, -0.027090501062144817),
    ("wfm", DataType::Phase, 2, 2, 0, 1, -0.06870858080718101, 0.03435429040359055),
    ("wfm", DataType::Phase, 2, 4, 0, 1, 0.12587121892499087, -0.0629356094624954),
    ("wfm", DataType::Phase, 2, 8, 0, 1, 0.23196284771712294, -0.1159814238585615),
    ("wfm", DataType::Phase, 2, 16, 0, 1, -0.1886854169887595, 0.09434270849437983),
    ("wfm", DataType::Phase, 2, 32, 0, 1, -7.562529339200097e-05, 3.781264669591171e-05),
    ("wfm", DataType::Phase, 3, 1, 0, 1, 0.05418100212428967, -0.027090501062144817),
    ("wfm", DataType::Phase, 3, 2, 0, 1, -0.06870858080718101, 0.03435429040359055),
    ("wfm", DataType::Phase, 3, 4, 0, 1, 0.12587121892499087, -0.0629356094624954),
    ("wfm", DataType::Phase, 3, 8, 0, 1, 0.23196284771712294, -0.1159814238585615),
    ("wfm", DataType::Phase, 3, 16, 0, 1, -0.1886854169887595, 0.09434270849437983),
    ("wfm", DataType::Phase, 3, 32, 0, 1, -7.562529339200097e-05, 3.781264669591171e-05),
    ("wfm", DataType::Rate, 2, 1, -2, 1, -1.9458789265500946, -0.02706053672495268),
    ("wfm", DataType::Rate, 2, 2, -2, 1, -2.283379888920239, 0.1416899444601194),
    ("wfm", DataType::Rate, 2, 4, -2, 1, -2.3574296049707932, 0.17871480248539673),
    ("wfm", DataType::Rate, 2, 8, -2, 1, -2.3015769802747412, 0.1507884901373706),
    ("wfm", DataType::Rate, 2, 16, -4, 2, -3.695307571704485, -0.15234621414775737),
    ("wfm", DataType::Rate, 2, 32, -2, 1, -2.4087288326184773, 0.20436441630923857),
    ("wfm", DataType::Rate, 3, 1, -2, 1, -1.9458789265500946, -0.02706053672495268),
    ("wfm", DataType::Rate, 3, 2, -2, 1, -2.283379888920239, 0.1416899444601194),
    ("wfm", DataType::Rate, 3, 4, -2, 1, -2.3574296049707932, 0.17871480248539673),
    ("wfm", DataType::Rate, 3, 8, -2, 1, -2.3015769802747412, 0.1507884901373706),
    ("wfm", DataType::Rate, 3, 16, -4, 2, -3.695307571704485, -0.15234621414775737),
    ("wfm", DataType::Rate, 3, 32, -2, 1, -2.4087288326184773, 0.20436441630923857),
    ("rwfm", DataType::Phase, 2, 1, -2, 2, -1.946386742113575, -0.026806628943212462),
    ("rwfm", DataType::Phase, 2, 2, -2, 2, -2.311675671600484, 0.15583783580024196),
    ("rwfm", DataType::Phase, 2, 4, -2, 2, -2.3117966333821354, 0.15589831669106782),
    ("rwfm", DataType::Phase, 2, 8, -2, 2, -2.1868918587353274, 0.09344592936766362),
    ("rwfm", DataType::Phase, 2, 16, -3, 2, -2.613866107372349, 0.3069330536861745),
    ("rwfm", DataType::Phase, 2, 32, -2, 2, -2.396983472841586, 0.19849173642079287),
    ("rwfm", DataType::Phase, 3, 1, -2, 2, -1.946386742113575, -0.026806628943212462),
    ("rwfm", DataType::Phase, 3, 2, -2, 2, -2.311675671600484, 0.15583783580024196),
    ("rwfm", DataType::Phase, 3, 4, -2, 2, -2.3117966333821354, 0.15589831669106782),
    ("rwfm", DataType::Phase, 3, 8, -2, 2, -2.1868918587353274, 0.09344592936766362),
    ("rwfm", DataType::Phase, 3, 16, -4, 3, -3.734139123698628, -0.13293043815068578),
    ("rwfm", DataType::Phase, 3, 32, -2, 2, -2.396983472841586, 0.19849173642079287),
    ("rwfm", DataType::Rate, 2, 1, -4, 2, -3.94638674211365, -0.02680662894317507),
    ("rwfm", DataType::Rate, 2, 2, -4, 2, -4.487245548225189, 0.24362277411259456),
    ("rwfm", DataType::Rate, 2, 4, -4, 2, -4.451222201307483, 0.22561110065374174),
    ("rwfm", DataType::Rate, 2, 8, -4, 2, -4.484699942330744, 0.24234997116537205),
    ("rwfm", DataType::Rate, 2, 16, -5, 2, -4.630294922561185, 0.31514746128059234),
    ("rwfm", DataType::Rate, 2, 32, -5, 2, -4.556600395332277, 0.2783001976661385),
    ("rwfm", DataType::Rate, 3, 1, -4, 2, -3.94638674211365, -0.02680662894317507),
    ("rwfm", DataType::Rate, 3, 2, -4, 2, -4.487245548225189, 0.24362277411259456),
    ("rwfm", DataType::Rate, 3, 4, -4, 2, -4.451222201307483, 0.22561110065374174),
    ("rwfm", DataType::Rate, 3, 8, -4, 2, -4.484699942330744, 0.24234997116537205),
    ("rwfm", DataType::Rate, 3, 16, -6, 3, -5.956683077840006, -0.02165846107999678),
    ("rwfm", DataType::Rate, 3, 32, -6, 3, -5.742552980807212, -0.12872350959639403),
];

#[test]
fn noise_id_matches_allantools() {
    let y = nbs14_1000();
    let cumsum = |v: &[f64], offset: f64| -> Vec<f64> {
        let mut s = 0.0;
        v.iter()
            .map(|&a| {
                s += a - offset;
                s
            })
            .collect()
    };
    let wfm = cumsum(&y, 0.5);
    let rwfm = cumsum(&wfm, 0.0);
    for (name, data_type, dmax, af, alpha, d, alpha_estimate, rho) in ALLANTOOLS_NOISE_ID {
        let x = match name {
            "wpm" => &y,
            "wfm" => &wfm,
            _ => &rwfm,
        };
        let id = noise_id_lag1(x, af, data_type, 0, dmax).unwrap();
        let what = format!("{name} {data_type:?} dmax={dmax} af={af}");
        assert_eq!((id.alpha, id.d), (alpha, d), "{what}");
        assert!(
            (id.rho - rho).abs() < 1e-9,
            "{what}: rho {} vs {rho}",
            id.rho
        );
        assert!((id.alpha_estimate - alpha_estimate).abs() < 2e-9, "{what}");
    }
}

#[test]
fn noise_id_errors() {
    let y = nbs14_1000();
    let e = noise_id_lag1(&y, 0, DataType::Phase, 0, 2).unwrap_err();
    assert!(matches!(e, NoiseError::InvalidParameter { name: "af", .. }));
    let e = noise_id_lag1(&y, 1, DataType::Phase, 3, 2).unwrap_err();
    assert!(matches!(
        e,
        NoiseError::InvalidParameter { name: "dmin", .. }
    ));
    // 1000 points decimated by 34 leave 30, by 35 only 29.
    assert!(noise_id_lag1(&y, 34, DataType::Phase, 0, 2).is_ok());
    let e = noise_id_lag1(&y, 35, DataType::Phase, 0, 2).unwrap_err();
    assert!(
        matches!(
            e,
            NoiseError::TooShort {
                name: "data",
                len: 1000,
                ..
            }
        ),
        "{e}"
    );
    assert!(noise_id_lag1(&y, 33, DataType::Rate, 0, 2).is_ok());
    assert!(noise_id_lag1(&y, 34, DataType::Rate, 0, 2).is_err());
    let e = noise_id_lag1(&[1.0, f64::NAN], 1, DataType::Phase, 0, 2).unwrap_err();
    assert!(matches!(
        e,
        NoiseError::NonFinite {
            name: "data",
            index: 1,
            ..
        }
    ));
    // A constant has nothing left after detrending.
    let e = noise_id_lag1(&[2.5; 100], 1, DataType::Phase, 0, 2).unwrap_err();
    assert!(
        matches!(e, NoiseError::InvalidParameter { name: "data", .. }),
        "{e}"
    );
    // Constant data in deviation(): zero deviations, alpha falls back to 0.
    let c = vec![1.5; 200];
    let r = oadev(&c, 1.0, DataType::Rate, &Taus::Octave).unwrap();
    assert!(r.devs.iter().all(|&v| v == 0.0));
    assert!(r.alpha.iter().all(|&a| a == 0));
    assert!(r.dev_low.iter().chain(&r.dev_high).all(|&v| v == 0.0));
}
