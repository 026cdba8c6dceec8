//! Contract: a curve the IEEE model does not apply to, or bad rate data, is an error
//! naming the field and the rule, the same from `fit` and `slope_readoff`, never a panic.

mod common;

use common::{FS, exact_curve, octaves};
use gyroalign_noise::NoiseModel;
use gyroalign_noise::allan::{AllanDeviation, Statistic};
use gyroalign_noise::identify::{fit, from_rate_data, slope_readoff};

#[test]
fn bad_input_is_an_error() {
    let good = exact_curve(&NoiseModel::white(1e-3), &octaves(0.01, 5), FS, |_| 10.0);
    let msg = |c: &AllanDeviation| {
        let e = fit(c).unwrap_err().to_string();
        assert_eq!(slope_readoff(c).unwrap_err().to_string(), e);
        e
    };
    let mut c = good.clone();
    c.taus.clear();
    c.devs.clear();
    c.edf.clear();
    assert_eq!(msg(&c), "adev.taus has 0 points: at least 1 needed");
    let mut c = good.clone();
    c.devs.pop();
    assert_eq!(
        msg(&c),
        "adev.devs = 4 values for 5 taus: must have one value per tau"
    );
    let mut c = good.clone();
    c.edf.push(1.0);
    assert_eq!(
        msg(&c),
        "adev.edf = 6 values for 5 taus: must have one value per tau"
    );
    let mut c = good.clone();
    c.devs[2] = f64::NAN;
    assert_eq!(msg(&c), "adev.devs[2] = NaN: data must be finite");
    let mut c = good.clone();
    c.taus[0] = f64::INFINITY;
    assert_eq!(msg(&c), "adev.taus[0] = inf: data must be finite");
    let mut c = good.clone();
    c.edf[4] = f64::NAN;
    assert_eq!(msg(&c), "adev.edf[4] = NaN: data must be finite");
    let mut c = good.clone();
    c.devs[1] = 0.0;
    assert_eq!(msg(&c), "adev.devs = 0 at index 1: must be > 0");
    let mut c = good.clone();
    c.edf[3] = -2.0;
    assert_eq!(msg(&c), "adev.edf = -2 at index 3: must be > 0");
    let mut c = good.clone();
    c.taus[3] = c.taus[2];
    assert_eq!(
        msg(&c),
        "adev.taus = 0.04 after 0.04 at index 3: must be strictly increasing"
    );
    let mut c = good.clone();
    c.statistic = Statistic::Mdev;
    assert_eq!(
        msg(&c),
        "adev.statistic = mdev: must be adev or oadev (the IEEE Std 952 model is that of the Allan variance)"
    );
    assert_eq!(
        from_rate_data(&[1.0; 100], 0.0).unwrap_err().to_string(),
        "fs = 0: must be finite and > 0"
    );
    assert!(
        from_rate_data(&[1.0, 2.0], 1.0)
            .unwrap_err()
            .to_string()
            .starts_with("data has 2 points")
    );
    assert_eq!(
        from_rate_data(&[1.0, f64::NAN, 0.0, 1.0], 1.0)
            .unwrap_err()
            .to_string(),
        "data[1] = NaN: data must be finite"
    );
    // Constant data: every deviation is 0, which the fit cannot weight.
    assert!(from_rate_data(&[1.0; 64], 1.0).is_err());
}
