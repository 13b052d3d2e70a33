//! A lesson's checks on a URDF arm's run (docs/model.md §18): the columns of [`ArmRun`] by
//! name, and a few quantities derived from them, each a column over the samples:
//!
//! | column | what |
//! |---|---|
//! | `e1`, `q3`, `tau2`, `u5`, ... | a recorded column of the arm's CSV (with the terms of (47)) |
//! | `x1-xd1` | the difference of two columns (the tool's deflection from its desired path) |
//! | `|u|`, `|e|`, `|tau|` | the Euclidean norm of `u1..un` (or `e1..e3`, ...) |
//! | `|q-q0|` | the norm of `q1..qn` minus their first sample: how far the joints moved |
//!
//! The same rules as the planar checks: an unknown column, a window that is empty or reaches
//! outside the run, a NaN are errors, never a pass.

use impedance_core::arm::ArmRun;

use super::check::{window_stat, Stat};

/// A column of an arm's run, or one derived from its columns.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ArmColumn {
    /// A recorded column.
    Col(String),
    /// `a-b`: one column minus another.
    Diff(String, String),
    /// `|p|`: the norm of `p1..pk`.
    Norm(String),
    /// `|p-p0|`: the norm of `p1..pk` minus their first sample.
    Drift(String),
}

/// The prefixes of an arm's columns (docs/model.md §18, `arm::columns_for`): per joint, per
/// axis, or single (`t`, `v`, `eta`).
const FAMILIES: [&str; 21] = [
    "t", "q", "qd", "x", "xd", "xt", "e", "eo", "fe", "xdot", "tau", "s", "v", "eta", "tm", "tf",
    "tg", "u", "ur", "tk", "tn",
];

/// A family's prefix (`u`).
fn is_family(s: &str) -> bool {
    FAMILIES.contains(&s)
}

/// A column's name: a family's prefix and an index (`u3`), or a single column (`t`).
fn is_name(s: &str) -> bool {
    let head = s.trim_end_matches(|c: char| c.is_ascii_digit());
    let index = &s[head.len()..];
    is_family(head) && (index.is_empty() || !index.starts_with('0'))
}

impl ArmColumn {
    /// Parses a column's text (see the module); `None`: not one.
    pub fn parse(s: &str) -> Option<ArmColumn> {
        if let Some(inner) = s.strip_prefix('|').and_then(|r| r.strip_suffix('|')) {
            if let Some((p, p0)) = inner.split_once('-') {
                return (is_family(p) && p0 == format!("{p}0")).then(|| ArmColumn::Drift(p.into()));
            }
            return is_family(inner).then(|| ArmColumn::Norm(inner.into()));
        }
        if let Some((a, b)) = s.split_once('-') {
            return (is_name(a) && is_name(b)).then(|| ArmColumn::Diff(a.into(), b.into()));
        }
        is_name(s).then(|| ArmColumn::Col(s.into()))
    }

    /// Its text.
    pub fn name(&self) -> String {
        match self {
            ArmColumn::Col(c) => c.clone(),
            ArmColumn::Diff(a, b) => format!("{a}-{b}"),
            ArmColumn::Norm(p) => format!("|{p}|"),
            ArmColumn::Drift(p) => format!("|{p}-{p}0|"),
        }
    }

    /// The columns `p1`, `p2`, ... of the run (none: an error).
    fn family(r: &ArmRun, p: &str) -> Result<Vec<usize>, String> {
        let cols: Vec<usize> = (1..).map_while(|i| r.col(&format!("{p}{i}"))).collect();
        if cols.is_empty() {
            Err(format!("the arm's run has no columns `{p}1`, `{p}2`, ..."))
        } else {
            Ok(cols)
        }
    }

    /// Its value at every sample of `r`.
    pub fn series(&self, r: &ArmRun) -> Result<Vec<f64>, String> {
        let col = |c: &str| {
            r.col(c)
                .ok_or_else(|| format!("the arm's run has no column `{c}`"))
        };
        let rows = 0..r.len();
        Ok(match self {
            ArmColumn::Col(c) => {
                let c = col(c)?;
                rows.map(|i| r.row(i)[c]).collect()
            }
            ArmColumn::Diff(a, b) => {
                let (a, b) = (col(a)?, col(b)?);
                rows.map(|i| r.row(i)[a] - r.row(i)[b]).collect()
            }
            ArmColumn::Norm(p) => {
                let cols = Self::family(r, p)?;
                rows.map(|i| norm(cols.iter().map(|&c| r.row(i)[c])))
                    .collect()
            }
            ArmColumn::Drift(p) => {
                let cols = Self::family(r, p)?;
                if r.is_empty() {
                    return Err("the run has no sample".into());
                }
                let first: Vec<f64> = cols.iter().map(|&c| r.row(0)[c]).collect();
                rows.map(|i| norm(cols.iter().zip(&first).map(|(&c, f)| r.row(i)[c] - f)))
                    .collect()
            }
        })
    }
}

fn norm(v: impl Iterator<Item = f64>) -> f64 {
    v.map(|x| x * x).sum::<f64>().sqrt()
}

/// A statistic of an arm's column over the samples with `from <= t <= to`: the window must lie
/// in the run and hold a sample, and every value in it be finite.
pub fn stat_of(
    r: &ArmRun,
    stat: Stat,
    column: &ArmColumn,
    from: f64,
    to: Option<f64>,
) -> Result<f64, String> {
    let t = ArmColumn::Col("t".into()).series(r)?;
    let all = column.series(r)?;
    let samples = t.iter().copied().zip(all);
    window_stat(
        stat,
        column.name(),
        r.params.sim.duration,
        from,
        to,
        samples,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arm_columns_parse() {
        use ArmColumn::*;
        assert_eq!(ArmColumn::parse("e1"), Some(Col("e1".into())));
        assert_eq!(
            ArmColumn::parse("x1-xd1"),
            Some(Diff("x1".into(), "xd1".into()))
        );
        assert_eq!(ArmColumn::parse("|u|"), Some(Norm("u".into())));
        assert_eq!(ArmColumn::parse("|q-q0|"), Some(Drift("q".into())));
        for bad in [
            "", "|q-p0|", "|u", "x1-", "-x1", "1e", "a b", "|q-q1|", "nope", "q0", "|nope|",
        ] {
            assert_eq!(ArmColumn::parse(bad), None, "{bad}");
        }
        for s in ["e1", "x1-xd1", "|u|", "|q-q0|"] {
            assert_eq!(ArmColumn::parse(s).unwrap().name(), s);
        }
    }

    #[test]
    fn derived_columns_have_their_known_values() {
        let mut p = impedance_core::arm::ArmParams::preset("panda-free").unwrap();
        p.sim.duration = 0.004;
        let mut r = impedance_core::arm::simulate_arm(&p, None).unwrap();
        // Known samples: a column of 1, 2, 3, ... in x1 and of 0.5 in xd1, q raised by i.
        let (x1, xd1, q1, q2) = (
            r.col("x1").unwrap(),
            r.col("xd1").unwrap(),
            r.col("q1").unwrap(),
            r.col("q2").unwrap(),
        );
        let w = r.width();
        for i in 0..r.len() {
            r.data[i * w + x1] = (i + 1) as f64;
            r.data[i * w + xd1] = 0.5;
            r.data[i * w + q1] += 3.0 * i as f64;
            r.data[i * w + q2] += 4.0 * i as f64;
        }
        let n = r.len();
        assert_eq!(n, 5);
        let d = ArmColumn::parse("x1-xd1").unwrap();
        assert_eq!(stat_of(&r, Stat::Final, &d, 0.0, None), Ok(4.5));
        assert_eq!(stat_of(&r, Stat::Max, &d, 0.0, Some(0.002)), Ok(2.5));
        let drift = ArmColumn::parse("|q-q0|").unwrap();
        // 3 and 4 rad per sample on q1, q2 (the run's own motion is under 1e-4 rad).
        let last = stat_of(&r, Stat::Final, &drift, 0.0, None).unwrap();
        assert!((last - 20.0).abs() < 1e-4, "{last}");
        assert_eq!(stat_of(&r, Stat::Min, &drift, 0.0, None), Ok(0.0));
        let u = ArmColumn::parse("|u|").unwrap();
        let by_hand: f64 = (1..=7)
            .map(|i| r.row(n - 1)[r.col(&format!("u{i}")).unwrap()].powi(2))
            .sum::<f64>()
            .sqrt();
        assert_eq!(stat_of(&r, Stat::Final, &u, 0.0, None), Ok(by_hand));
        // The rules of every window.
        assert!(
            stat_of(&r, Stat::Final, &d, 0.0, Some(0.005)).is_err(),
            "outside"
        );
        assert!(
            stat_of(&r, Stat::Final, &d, 0.0011, Some(0.0019)).is_err(),
            "empty"
        );
        assert!(stat_of(&r, Stat::Final, &ArmColumn::Col("nope".into()), 0.0, None).is_err());
        assert!(stat_of(&r, Stat::Final, &ArmColumn::Norm("nope".into()), 0.0, None).is_err());
        r.data[2 * w + x1] = f64::NAN;
        assert!(stat_of(&r, Stat::Max, &d, 0.0, None).is_err(), "a NaN");
    }
}

#[cfg(test)]
mod judged {
    use super::super::{Check, Outcome, Setup};
    use crate::robot::setup::{ArmSetup, Robot};
    use serde_json::json;

    fn check(what: &str) -> Check {
        Check {
            what: what.into(),
            max: Some(1e9),
            ..Check::default()
        }
    }

    /// A check measures what its run's arm has: the planar arm's models, pulls and step
    /// responses are errors on a URDF arm's run, an arm's derived columns on a planar run.
    #[test]
    fn a_check_that_does_not_fit_the_run_s_arm_is_an_error() {
        let sets = vec![("sim.duration".to_string(), json!(0.01))];
        let a = ArmSetup::new(Robot::Panda, "panda-free", sets).unwrap();
        let arm = Outcome::of(Setup::Arm(a));
        for what in [
            "max_error_mm[0]",
            "torque_peak_nm[6]",
            "final(e1)",
            "max(|u|)",
            "final(|q-q0|)",
            "max_abs(x1-xd1, 0, 0.01)",
        ] {
            let j = check(what).judge(&arm, &arm);
            assert!(j.as_ref().is_ok_and(|j| j.holds), "{what}: {j:?}");
        }
        for what in [
            "pull_mm(0.05)",
            "zeta_free[0]",
            "predicted_radius",
            "overshoot_pct(x1, 0, 0.01)",
            "no_such_metric",
            "max(e1, 0, 0.02)",
            "max(fe3, 0.0051, 0.0059)",
        ] {
            assert!(check(what).judge(&arm, &arm).is_err(), "{what}");
        }
        let mut p = impedance_core::Params::preset(impedance_core::Scenario::Paper1);
        p.sim.duration = 0.01;
        let planar = Outcome::new(p);
        for what in ["max(|u|)", "final(x1-xd1)", "final(|q-q0|)"] {
            assert!(check(what).judge(&planar, &planar).is_err(), "{what}");
        }
        assert!(check("max(e1)")
            .judge(&planar, &planar)
            .is_ok_and(|j| j.holds));
    }
}
