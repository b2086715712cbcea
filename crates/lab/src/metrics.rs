//! Metrics of one run, computed from its record.

use oaca_control::Law;
use oaca_sim::{Record, ViolationKind};

/// Errors in one space (joint or task): one value per axis.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisMetrics {
    /// Mean absolute error over all samples, the paper's eq. 5.
    pub mae: Vec<f64>,
    /// Largest excursion past zero error, opposite to the error each stretch of the
    /// reference started with (stretches are split at reference jumps).
    pub overshoot: Vec<f64>,
    /// Largest rise of `|e|` after the error first heads for zero, per stretch ([`growth`]).
    pub growth: Vec<f64>,
    /// Time after which `|e|` stays within 2% of its initial value (None: never).
    pub settling_time: Vec<Option<f64>>,
    /// The longest any stretch of the reference took, from its start, to bring `|e|`
    /// within [`WITHIN`] for the rest of the stretch (None: some stretch never did).
    pub time_within: Vec<Option<f64>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RunMetrics {
    pub joint: AxisMetrics,
    pub task: AxisMetrics,
    /// Of the torque applied.
    pub peak_torque: Vec<f64>,
    pub rms_torque: Vec<f64>,
    /// Of the controller's command, before the plant clipped it.
    pub peak_command: Vec<f64>,
    /// The largest `|τ_cmd| / τ_max` over the joints with a torque limit (0 without one).
    pub command_over_limit: f64,
    /// The largest distance beyond a position limit (rad or m) and beyond a velocity
    /// limit, as the plant saw them at every integration step.
    pub position_violation: f64,
    pub velocity_violation: f64,
    /// The largest distance a joint-space reference went beyond a position limit before it
    /// was clamped.
    pub reference_beyond: f64,
    /// Share of axis-samples under each law, in the order of [`Law::ALL`].
    pub law_share: [f64; Law::ALL.len()],
}

/// The settling band as a share of the initial error.
pub const SETTLING_BAND: f64 = 0.02;

/// The band of [`AxisMetrics::time_within`] (rad or m).
pub const WITHIN: f64 = 1e-3;

impl RunMetrics {
    /// The errors are measured against the target ([`Record::q_target`],
    /// [`Record::x_target`]): the raw target of a shaped reference, else the reference.
    pub fn of(record: &Record) -> Self {
        let joint = axis_metrics(record, record.q_target(), &record.q, record.dof);
        let task = axis_metrics(record, record.x_target(), &record.x, record.task_dim);
        let n = record.len().max(1) as f64;
        let mut peak_torque = vec![0.0; record.dof];
        let mut rms_torque = vec![0.0; record.dof];
        for j in 0..record.dof {
            for tau in Record::column(&record.tau, record.dof, j) {
                peak_torque[j] = f64::max(peak_torque[j], tau.abs());
                rms_torque[j] += tau * tau;
            }
            rms_torque[j] = (rms_torque[j] / n).sqrt();
        }
        let mut peak_command = vec![0.0; record.dof];
        let mut command_over_limit = 0.0_f64;
        for j in 0..record.dof {
            for tau in Record::column(&record.tau_cmd, record.dof, j) {
                peak_command[j] = f64::max(peak_command[j], tau.abs());
            }
            let limit = record.limits.torque[j];
            if limit.is_finite() {
                command_over_limit = command_over_limit.max(peak_command[j] / limit);
            }
        }
        let worst = |kind: ViolationKind| {
            record
                .violations
                .iter()
                .filter(|v| v.kind == kind)
                .fold(0.0_f64, |m, v| m.max(v.amount))
        };
        let mut law_share = [0.0; Law::ALL.len()];
        for law in &record.laws {
            law_share[*law as usize] += 1.0;
        }
        let total = record.laws.len().max(1) as f64;
        law_share.iter_mut().for_each(|s| *s /= total);
        Self {
            joint,
            task,
            peak_torque,
            rms_torque,
            peak_command,
            command_over_limit,
            position_violation: worst(ViolationKind::Position),
            velocity_violation: worst(ViolationKind::Velocity),
            reference_beyond: record
                .reference_beyond
                .iter()
                .fold(0.0_f64, |m, &b| m.max(b)),
            law_share,
        }
    }

    pub fn share(&self, law: Law) -> f64 {
        self.law_share[law as usize]
    }
}

fn axis_metrics(record: &Record, reference: &[f64], actual: &[f64], width: usize) -> AxisMetrics {
    let mut m = AxisMetrics {
        mae: Vec::new(),
        overshoot: Vec::new(),
        growth: Vec::new(),
        settling_time: Vec::new(),
        time_within: Vec::new(),
    };
    for i in 0..width {
        let errors: Vec<f64> = Record::column(reference, width, i)
            .zip(Record::column(actual, width, i))
            .map(|(r, a)| r - a)
            .collect();
        m.mae.push(mean_absolute(&errors));
        m.overshoot
            .push(overshoot(&errors, &record.t, &record.discontinuities));
        m.growth
            .push(growth(&errors, &record.t, &record.discontinuities));
        m.settling_time.push(settling_time(&errors, &record.t));
        m.time_within
            .push(time_within(&errors, &record.t, &record.discontinuities));
    }
    m
}

/// The longest time, over the stretches of the reference, from a stretch's start until
/// `|e|` stays within [`WITHIN`] to its end. A stretch that a jump cuts short before the
/// error gets there does not count; `None` if the run ends outside the band.
pub fn time_within(errors: &[f64], t: &[f64], jumps: &[f64]) -> Option<f64> {
    let mut worst = 0.0_f64;
    for range in stretches(t, jumps) {
        let (start, stretch) = (range.start, &errors[range.clone()]);
        match stretch.iter().rposition(|e| e.is_nan() || e.abs() > WITHIN) {
            None => {}
            Some(k) if start + k + 1 < range.end => worst = worst.max(t[start + k + 1] - t[start]),
            Some(_) if range.end == errors.len() => return None,
            Some(_) => {}
        }
    }
    Some(worst)
}

/// Eq. 5: `Σ |desired - realised| / N`.
pub fn mean_absolute(errors: &[f64]) -> f64 {
    if errors.is_empty() {
        return f64::NAN;
    }
    errors.iter().map(|e| e.abs()).sum::<f64>() / errors.len() as f64
}

/// The stretches of a run between reference jumps, as index ranges: each runs to the first
/// sample at or after the next jump.
fn stretches<'a>(
    t: &'a [f64],
    jumps: &'a [f64],
) -> impl Iterator<Item = std::ops::Range<usize>> + 'a {
    let mut start = 0;
    std::iter::from_fn(move || {
        if start >= t.len() {
            return None;
        }
        let end = jumps
            .iter()
            .find(|&&j| j > t[start])
            .map(|&j| t.partition_point(|&ti| ti < j))
            .unwrap_or(t.len())
            .max(start + 1);
        let range = start..end;
        start = end;
        Some(range)
    })
}

/// Largest excursion past zero against the sign each stretch started with: the sign of
/// its first error that is clear of zero (a stretch that starts on the reference takes
/// the sign of its first departure). NaN if any error is NaN.
pub fn overshoot(errors: &[f64], t: &[f64], jumps: &[f64]) -> f64 {
    if errors.iter().any(|e| e.is_nan()) {
        return f64::NAN;
    }
    let clear = 1e-9 * errors.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
    let mut worst = 0.0_f64;
    for range in stretches(t, jumps) {
        let stretch = &errors[range];
        if let Some(first) = stretch.iter().position(|e| e.abs() > clear) {
            let sign = stretch[first].signum();
            for e in &stretch[first..] {
                worst = worst.max(-sign * e);
            }
        }
    }
    worst
}

/// Largest rise of `|e|` after the error first heads for zero, in each stretch of the
/// reference: an axis that arrives and then backs away, which a count of sign changes
/// never sees. A crossing counts too, as `|e|` rising again from zero. NaN if any error
/// is NaN.
pub fn growth(errors: &[f64], t: &[f64], jumps: &[f64]) -> f64 {
    if errors.iter().any(|e| e.is_nan()) {
        return f64::NAN;
    }
    let mut worst = 0.0_f64;
    for range in stretches(t, jumps) {
        let stretch = &errors[range];
        let Some(start) = stretch.windows(2).position(|w| w[1].abs() < w[0].abs()) else {
            continue;
        };
        let mut lowest = f64::INFINITY;
        for (k, e) in stretch[start..].iter().enumerate() {
            // |e| passes through zero between samples of opposite sign.
            if k > 0 && e * stretch[start + k - 1] < 0.0 {
                lowest = 0.0;
            }
            worst = worst.max(e.abs() - lowest);
            lowest = lowest.min(e.abs());
        }
    }
    worst
}

/// Time after which `|e|` stays within [`SETTLING_BAND`] of `|e(0)|`; zero if it never
/// leaves the band, `None` if it is still outside at the end.
pub fn settling_time(errors: &[f64], t: &[f64]) -> Option<f64> {
    let first = *errors.first()?;
    if first.is_nan() {
        return None;
    }
    let band = (SETTLING_BAND * first.abs()).max(1e-12);
    match errors.iter().rposition(|e| e.is_nan() || e.abs() > band) {
        None => Some(0.0),
        Some(k) if k + 1 < errors.len() => Some(t[k + 1]),
        Some(_) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn growth_is_a_return_after_the_approach_started() {
        let t: Vec<f64> = (0..6).map(f64::from).collect();
        // Rising first is not growth: the approach starts at the peak.
        assert_eq!(growth(&[0.5, 1.0, 0.4, 0.1, 0.1, 0.0], &t, &[]), 0.0);
        // Arrives at 0.1, then backs away to 0.3.
        assert!((growth(&[1.0, 0.5, 0.1, 0.2, 0.3, 0.2], &t, &[]) - 0.2).abs() < 1e-15);
        // A crossing to -0.25 is a rise of |e| from zero.
        assert_eq!(growth(&[1.0, 0.5, 0.25, -0.25, -0.125, 0.0], &t, &[]), 0.25);
        // A jump starts a new stretch: the rise across it does not count.
        assert_eq!(growth(&[1.0, 0.5, 0.9, 0.4, 0.2, 0.1], &t, &[2.0]), 0.0);
        assert!(growth(&[1.0, f64::NAN], &t[..2], &[]).is_nan());
    }

    #[test]
    fn overshoot_is_measured_per_stretch() {
        let t: Vec<f64> = (0..6).map(|k| k as f64).collect();
        // Starts positive, crosses to -0.2; after the jump at t=3 starts negative, crosses to 0.5.
        let e = [1.0, -0.2, 0.0, -1.0, 0.5, 0.1];
        assert_eq!(overshoot(&e, &t, &[]), 1.0);
        assert!((overshoot(&e, &t, &[3.0]) - 0.5).abs() < 1e-15);
        assert_eq!(overshoot(&[1.0, 0.5, 0.0], &t[..3], &[]), 0.0);
        // Starting on the reference: the first departure sets the sign.
        assert_eq!(overshoot(&[0.0, 0.4, -0.1], &t[..3], &[]), 0.1);
        assert!(overshoot(&[1.0, f64::NAN], &t[..2], &[]).is_nan());
    }

    #[test]
    fn settling_and_mae() {
        let t = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(settling_time(&[1.0, 0.5, 0.01, 0.0], &t), Some(2.0));
        assert_eq!(settling_time(&[1.0, 0.5, 0.01, 0.5], &t), None);
        assert_eq!(settling_time(&[1.0, 0.01, 0.01, 0.0], &t), Some(1.0));
        assert!((mean_absolute(&[1.0, -3.0]) - 2.0).abs() < 1e-15);
    }
}
