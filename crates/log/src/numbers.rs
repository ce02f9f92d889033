//! The numbers of a message, visited in a fixed order. The simulation thread
//! copies them out of its filled message into a batch (a few hundred `f64`s a
//! step, no allocation); the writer thread copies them into its own copy of the
//! same message, whose names, array lengths and optional fields were fixed when
//! the run started, and encodes that as JSON. So the JSON encoding, like the
//! compression, happens off the simulation thread.

use super::messages::*;
use super::scene::{CubePrimitive, LinePrimitive, Pose, SceneEntity, SceneUpdate, Vector3};

/// A message whose numbers can be read out and written back in a fixed order.
/// Optional fields take part when present; which ones are present never
/// changes during a run.
pub trait Numbers {
    /// Calls `f` on every number, in order.
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64));
}

fn int<T: Copy + TryFrom<u64> + Into<u64>>(x: &mut T, f: &mut dyn FnMut(&mut f64)) {
    let mut v = (*x).into() as f64;
    f(&mut v);
    if let Ok(back) = T::try_from(v as u64) {
        *x = back;
    }
}

fn flag(x: &mut bool, f: &mut dyn FnMut(&mut f64)) {
    let mut v = if *x { 1.0 } else { 0.0 };
    f(&mut v);
    *x = v != 0.0;
}

fn opt(x: &mut Option<f64>, f: &mut dyn FnMut(&mut f64)) {
    if let Some(v) = x {
        f(v);
    }
}

impl Numbers for Timestamp {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        int(&mut self.sec, f);
        int(&mut self.nsec, f);
    }
}

/// timestamp, t_s, step: the head of every railvti message.
fn head(ts: &mut Timestamp, t_s: &mut f64, step: &mut u64, f: &mut dyn FnMut(&mut f64)) {
    ts.numbers(f);
    f(t_s);
    int(step, f);
}

impl Numbers for VehicleState {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        for car in &mut self.cars {
            f(&mut car.x_m);
            for b in &mut car.bodies {
                f(&mut b.x_m);
                f(&mut b.bounce_m);
                f(&mut b.bounce_m_per_s);
                f(&mut b.bounce_m_per_s2);
                opt(&mut b.pitch_rad, f);
                opt(&mut b.pitch_rad_per_s, f);
                opt(&mut b.pitch_rad_per_s2, f);
            }
        }
    }
}

impl Numbers for WheelRailContact {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        for w in &mut self.wheels {
            f(&mut w.x_m);
            f(&mut w.force_n);
            f(&mut w.penetration_m);
            f(&mut w.rail_w_m);
            f(&mut w.irregularity_m);
            f(&mut w.wheel_z_m);
            flag(&mut w.in_contact, f);
        }
    }
}

impl Numbers for AxialForce {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        f(&mut self.force_n);
        opt(&mut self.temperature_change_c, f);
    }
}

impl Numbers for RailDeflection {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        // x_m and sleeper_x_m are fixed for the run
        self.w_m.iter_mut().for_each(&mut *f);
        self.theta_rad.iter_mut().for_each(&mut *f);
        self.sleeper_w_m.iter_mut().for_each(&mut *f);
    }
}

impl Numbers for TrackProbes {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        for p in &mut self.probes {
            f(&mut p.displacement_m);
            f(&mut p.velocity_m_per_s);
            f(&mut p.acceleration_m_per_s2);
            opt(&mut p.foundation_pressure_n_per_m, f);
            opt(&mut p.sleeper_displacement_m, f);
            opt(&mut p.pad_force_n, f);
            opt(&mut p.ballast_force_n, f);
        }
    }
}

impl Numbers for SolverStep {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        head(&mut self.timestamp, &mut self.t_s, &mut self.step, f);
        f(&mut self.front_x_m);
        int(&mut self.newton_iterations, f);
        f(&mut self.newton_residual_n);
        int(&mut self.separations, f);
        int(&mut self.wheels_in_contact, f);
    }
}

fn vector(v: &mut Vector3, f: &mut dyn FnMut(&mut f64)) {
    f(&mut v.x);
    f(&mut v.y);
    f(&mut v.z);
}

fn pose(p: &mut Pose, f: &mut dyn FnMut(&mut f64)) {
    vector(&mut p.position, f);
    let q = &mut p.orientation;
    f(&mut q.x);
    f(&mut q.y);
    f(&mut q.z);
    f(&mut q.w);
}

fn entity(e: &mut SceneEntity, f: &mut dyn FnMut(&mut f64)) {
    e.timestamp.numbers(f);
    for CubePrimitive { pose: p, .. } in &mut e.cubes {
        pose(p, f);
    }
    for LinePrimitive {
        pose: p, points, ..
    } in &mut e.lines
    {
        pose(p, f);
        points.iter_mut().for_each(|v| vector(v, f));
    }
}

impl Numbers for SceneUpdate {
    fn numbers(&mut self, f: &mut dyn FnMut(&mut f64)) {
        for e in &mut self.entities {
            entity(e, f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_copy_a_message_into_a_template() {
        let mut filled = WheelRailContact {
            timestamp: Timestamp { sec: 1, nsec: 5 },
            t_s: 1.000_000_005,
            step: 7,
            wheels: vec![WheelContact {
                wheel: "w".into(),
                x_m: 1.5,
                force_n: -2.0,
                in_contact: true,
                ..WheelContact::default()
            }],
        };
        let mut values = Vec::new();
        filled.numbers(&mut |x| values.push(*x));
        let mut template = WheelRailContact {
            wheels: vec![WheelContact {
                wheel: "w".into(),
                ..WheelContact::default()
            }],
            ..WheelRailContact::default()
        };
        let mut it = values.iter();
        template.numbers(&mut |x| *x = *it.next().unwrap());
        assert!(it.next().is_none());
        assert_eq!(template, filled);
    }
}
