//! The node's and the replay's output messages from model results: `LiftPrediction`,
//! `WrenchStamped` (the fin frame of MODEL.md §10) and `LiftCurve`.

use crate::model::{Model, Mount, Prediction, QueryError};
use crate::msgs::{Header, LiftCurve, LiftPrediction, Time, Vector3, Wrench, WrenchStamped};

fn header(stamp: i64, frame_id: &str) -> Header {
    Header {
        stamp: Time::from_nanos(stamp),
        frame_id: frame_id.to_string(),
    }
}

/// A model prediction as the published message.
pub fn to_message(p: &Prediction, stamp: i64, frame_id: &str, status: u8, status_text: String) -> LiftPrediction {
    LiftPrediction {
        header: header(stamp, frame_id),
        flow_speed: p.flow_speed,
        angle_of_attack: p.angle_of_attack,
        lift: p.lift,
        lift_coefficient: p.lift_coefficient,
        stall_fraction: p.stall_fraction,
        stall_margin: p.stall_margin,
        onset_margin: p.onset_margin,
        lift_slope: p.lift_slope,
        validity_number: p.validity_number,
        drag: p.drag,
        drag_coefficient: p.drag_coefficient,
        root_bending_moment: p.root_bending_moment,
        span_center_of_pressure: p.span_center_of_pressure,
        status,
        status_text,
    }
}

/// A prediction's numbers in the order of the message's numeric fields
/// ([`LiftPrediction::numbers`], the order of [`to_message`]'s fields).
pub fn numbers(p: &Prediction) -> [f64; 13] {
    [
        p.flow_speed,
        p.angle_of_attack,
        p.lift,
        p.lift_coefficient,
        p.stall_fraction,
        p.stall_margin,
        p.onset_margin,
        p.lift_slope,
        p.validity_number,
        p.drag,
        p.drag_coefficient,
        p.root_bending_moment,
        p.span_center_of_pressure,
    ]
}

/// The wrench of a prediction in the fin frame (MODEL.md §10), same header.
///
/// x along the chord toward the leading edge, z along the span root → tip, y = z × x; the
/// flow relative to the fin is U(−cos α, sin α, 0), so lift (perpendicular to it) is
/// L(sin α, cos α, 0) and drag (along it) D(−cos α, sin α, 0). Torque about the root
/// quarter-chord point with the force at (0, 0, y_cp) for a `wall` mount; 0 for `free`
/// (the whole wing about its centre). An `INVALID_INPUT` prediction has all numbers 0 and
/// so gives the zero wrench.
pub fn wrench(p: &LiftPrediction, mount: Mount) -> WrenchStamped {
    let (s, c) = p.angle_of_attack.sin_cos();
    let force = Vector3 {
        x: p.lift * s - p.drag * c,
        y: p.lift * c + p.drag * s,
        z: 0.0,
    };
    let torque = match mount {
        Mount::Wall => {
            let y_cp = p.span_center_of_pressure;
            Vector3 {
                x: -y_cp * force.y,
                y: y_cp * force.x,
                z: 0.0,
            }
        }
        Mount::Free => Vector3::default(),
    };
    WrenchStamped {
        header: p.header.clone(),
        wrench: Wrench { force, torque },
    }
}

/// The lift curve message of `model` at `reference_speed` on the angles `alphas`.
pub fn curve_message(
    model: &Model,
    reference_speed: f64,
    alphas: &[f64],
    frame_id: &str,
    stamp: i64,
) -> Result<LiftCurve, QueryError> {
    let c = model.curve(reference_speed, alphas)?;
    let column = |f: fn(&crate::model::CurvePoint) -> f64| c.points.iter().map(f).collect::<Vec<_>>();
    Ok(LiftCurve {
        header: header(stamp, frame_id),
        reference_speed: c.flow_speed,
        angle_of_attack: column(|p| p.alpha),
        lift_coefficient: column(|p| p.lift_coefficient),
        stall_fraction: column(|p| p.stall_fraction),
        alpha_onset: c.summary.alpha_onset,
        alpha_clmax: c.summary.alpha_clmax,
        cl_max: c.summary.cl_max,
        alpha_full: c.summary.alpha_full,
        drag_coefficient: column(|p| p.drag_coefficient),
        aspect_ratio: model.aspect_ratio(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pred(alpha: f64, lift: f64, drag: f64, y_cp: f64) -> LiftPrediction {
        LiftPrediction {
            angle_of_attack: alpha,
            lift,
            drag,
            span_center_of_pressure: y_cp,
            ..Default::default()
        }
    }

    fn near(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn numbers_are_the_message_fields_in_message_order() {
        // the replay encodes `numbers` as the message's float64 fields: the same order as
        // `to_message` fills them and `LiftPrediction::numbers` lists them
        // a bumped wing, partly stalled: every field a different number, so that a swap
        // cannot pass unseen
        let mut params = crate::model::ModelParams::smooth().with_bumps(0.1, 12);
        params.numerics.stations = 64;
        let m = crate::model::Model::new(&params).unwrap();
        let distinct = |p: &crate::model::Prediction| {
            let mut bits = numbers(p).map(f64::to_bits).to_vec();
            bits.sort_unstable();
            bits.dedup();
            bits.len() == 13
        };
        let p = (0..60)
            .map(|k| m.evaluate(2.0, 0.1 + 0.005 * k as f64).unwrap())
            .find(distinct)
            .expect("a prediction with 13 distinct numbers");
        let want = to_message(&p, 7, "f", 0, "ok".into())
            .numbers()
            .map(|(_, x)| x.to_bits());
        assert_eq!(numbers(&p).map(f64::to_bits), want);
    }

    #[test]
    fn wrench_at_zero_alpha_is_lift_along_y_and_drag_along_minus_x() {
        // α = 0: the flow comes along −x, so drag is −x and lift +y (the mapping must
        // hold for any L, D, even though a real wing has L = 0 there)
        let w = wrench(&pred(0.0, 10.0, 2.0, 0.5), Mount::Free).wrench;
        assert!(near(w.force.x, -2.0) && near(w.force.y, 10.0) && w.force.z == 0.0);
        assert_eq!(w.torque, Vector3::default());
    }

    #[test]
    fn wrench_projects_onto_the_flow_as_drag_and_across_it_as_lift() {
        // independent check by projection: flow direction f = (−cos α, sin α), lift
        // direction n = (sin α, cos α) ⟂ f; F·f = D and F·n = L for either sign of α
        for alpha in [0.3f64, -0.3, 1.2, -0.05] {
            let (l, d) = (7.0 * alpha.signum(), 1.5);
            let f = wrench(&pred(alpha, l, d, 0.0), Mount::Free).wrench.force;
            let along = -f.x * alpha.cos() + f.y * alpha.sin();
            let across = f.x * alpha.sin() + f.y * alpha.cos();
            assert!(near(along, d), "{alpha}: F·flow {along} vs D {d}");
            assert!(near(across, l), "{alpha}: F·n {across} vs L {l}");
            // F_y has the sign of α (lift dominates at these numbers)
            assert!(f.y * alpha > 0.0, "{alpha}: F_y {}", f.y);
        }
    }

    #[test]
    fn wall_torque_is_the_moment_of_the_force_at_the_centre_of_pressure() {
        // r × F with r = (0, 0, y_cp): (−y_cp F_y, y_cp F_x, 0), written out by hand
        let (alpha, l, d, y): (f64, f64, f64, f64) = (0.2, 30.0, 4.0, 0.8);
        let fx = l * alpha.sin() - d * alpha.cos();
        let fy = l * alpha.cos() + d * alpha.sin();
        let w = wrench(&pred(alpha, l, d, y), Mount::Wall).wrench;
        assert!(near(w.torque.x, -y * fy) && near(w.torque.y, y * fx) && w.torque.z == 0.0);
        assert_eq!(
            wrench(&pred(alpha, l, d, y), Mount::Free).wrench.torque,
            Vector3::default()
        );
    }

    #[test]
    fn invalid_input_gives_the_zero_wrench() {
        let p = LiftPrediction {
            status: LiftPrediction::STATUS_INVALID_INPUT,
            ..Default::default()
        };
        let w = wrench(&p, Mount::Wall).wrench;
        assert_eq!(w, Wrench::default());
    }
}
