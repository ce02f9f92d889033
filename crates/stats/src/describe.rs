//! Descriptive statistics of one sample: mean, standard deviation, the
//! mean's standard error and Student's t interval, and quantiles by
//! Hyndman and Fan's type 7 (R's and NumPy's default).

use statrs::distribution::{ContinuousCDF, StudentsT};

/// The quantiles every output reports: column name and level.
pub const QUANTILES: [(&str, f64); 4] = [("q05", 0.05), ("q50", 0.5), ("q95", 0.95), ("q99", 0.99)];

/// The two-sided confidence level of every interval (95 %).
pub const CONFIDENCE: f64 = 0.95;

/// The quantile at level `p` (0..=1) of `sorted` (ascending, no NaN, not
/// empty), Hyndman and Fan (1996) type 7: with `h = (n - 1) p`, the value
/// `x[floor h] + (h - floor h) (x[floor h + 1] - x[floor h])` (0-based).
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    assert!(n > 0, "quantile of an empty sample");
    let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// The mean of `xs` (not empty).
pub fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The sample standard deviation (divisor `n - 1`), by two passes; `None`
/// for fewer than 2 values.
pub fn sd(xs: &[f64]) -> Option<f64> {
    if xs.len() < 2 {
        return None;
    }
    let m = mean(xs);
    let ss: f64 = xs.iter().map(|x| (x - m) * (x - m)).sum();
    Some((ss / (xs.len() - 1) as f64).sqrt())
}

/// Student's t quantile `t_{dof, (1 + CONFIDENCE) / 2}`: the half-width of
/// the mean's interval in standard errors.
pub fn t_factor(dof: usize) -> f64 {
    StudentsT::new(0.0, 1.0, dof as f64)
        .map(|t| t.inverse_cdf(0.5 + CONFIDENCE / 2.0))
        .unwrap_or(f64::NAN)
}

/// What one sample's values give.
#[derive(Clone, Debug, PartialEq)]
pub struct Describe {
    /// Values used (finite ones).
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Sample standard deviation (`None` for n < 2).
    pub sd: Option<f64>,
    /// Standard error of the mean, `sd / sqrt(n)` (`None` for n < 2).
    pub se_mean: Option<f64>,
    /// The mean's 95 % interval, `mean -+ t_{n-1} se` (`None` for n < 2).
    pub mean_interval: Option<(f64, f64)>,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// The values at [`QUANTILES`], in that order.
    pub quantiles: [f64; 4],
}

/// The statistics of `values` (the finite ones; `None` if there are none).
pub fn describe(values: &[f64]) -> Option<Describe> {
    let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if sorted.is_empty() {
        return None;
    }
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let m = mean(&sorted);
    let sd = sd(&sorted);
    let se_mean = sd.map(|s| s / (n as f64).sqrt());
    let mean_interval = se_mean.map(|se| {
        let h = t_factor(n - 1) * se;
        (m - h, m + h)
    });
    Some(Describe {
        n,
        mean: m,
        sd,
        se_mean,
        mean_interval,
        min: sorted[0],
        max: sorted[n - 1],
        quantiles: QUANTILES.map(|(_, p)| quantile(&sorted, p)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_1_to_100_are_type_7() {
        // R: quantile(1:100, c(.05, .5, .95, .99)) = 5.95 50.50 95.05 99.01
        let xs: Vec<f64> = (1..=100).map(f64::from).collect();
        let d = describe(&xs).unwrap();
        for (got, want) in d.quantiles.iter().zip([5.95, 50.5, 95.05, 99.01]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert_eq!((d.min, d.max, d.mean), (1.0, 100.0, 50.5));
        // sd of 1..n is sqrt(n (n + 1) / 12)
        assert!((d.sd.unwrap() - (100.0f64 * 101.0 / 12.0).sqrt()).abs() < 1e-12);
        assert_eq!(quantile(&[3.0], 0.99), 3.0);
        assert_eq!(quantile(&[1.0, 2.0], 0.0), 1.0);
        assert_eq!(quantile(&[1.0, 2.0], 1.0), 2.0);
    }

    #[test]
    fn one_value_has_no_spread_and_non_finite_values_are_not_used() {
        let d = describe(&[f64::NAN, 4.0, f64::INFINITY]).unwrap();
        assert_eq!(d.n, 1);
        assert_eq!(
            (d.mean, d.sd, d.se_mean, d.mean_interval),
            (4.0, None, None, None)
        );
        assert_eq!(d.quantiles, [4.0; 4]);
        assert!(describe(&[f64::NAN]).is_none());
    }

    #[test]
    fn the_t_factor_is_students() {
        // t_{9, 0.975} = 2.262157, t_{1, 0.975} = 12.7062 (tables); -> z = 1.959964
        assert!((t_factor(9) - 2.262157).abs() < 1e-6, "{}", t_factor(9));
        assert!((t_factor(1) - 12.706205).abs() < 1e-5, "{}", t_factor(1));
        assert!((t_factor(100_000) - 1.959964).abs() < 1e-4);
        let d = describe(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]).unwrap();
        let (lo, hi) = d.mean_interval.unwrap();
        let se = (55.0f64 / 6.0).sqrt() / 10f64.sqrt();
        assert!((hi - lo - 2.0 * 2.262157 * se).abs() < 1e-5);
    }
}
