//! Turns a [`StepView`] into the railvti messages. Each message is built once
//! for the model (names, positions, array lengths) and then only its numbers
//! are overwritten, so logging a step allocates nothing.

use super::messages::*;
use railvti_core::model::Model;
use railvti_core::model::support::SupportModel;
use railvti_core::observer::StepView;

/// Keeps every railvti message of a run, ready to be refilled.
#[derive(Clone, Debug)]
pub struct Capture {
    /// `/vehicle/state`.
    pub vehicle: VehicleState,
    /// `/contact/wheel_rail`.
    pub contact: WheelRailContact,
    /// `/rail/axial_force`.
    pub axial: AxialForce,
    /// `/rail/deflection`.
    pub deflection: RailDeflection,
    /// `/track/probes`.
    pub probes: TrackProbes,
    /// `/solver/step`.
    pub solver: SolverStep,
    /// Per car: indices into `model.vehicle.bodies`.
    car_bodies: Vec<Vec<usize>>,
    /// Per car: the smallest offset behind the leading wheel of its wheels.
    car_offset_m: Vec<f64>,
    /// Per probe: the nearest sleeper (discrete support).
    probe_sleeper: Vec<Option<usize>>,
}

/// Number of cars of the vehicle (at least 1).
pub fn car_count(model: &Model) -> usize {
    let v = &model.vehicle;
    v.wheels
        .iter()
        .map(|w| w.car)
        .chain(v.bodies.iter().map(|b| b.car))
        .max()
        .map_or(1, |c| c + 1)
}

impl Capture {
    /// Messages shaped for `model`.
    pub fn new(model: &Model) -> Self {
        let v = &model.vehicle;
        let cars = car_count(model);
        let mut car_bodies = vec![Vec::new(); cars];
        for (i, b) in v.bodies.iter().enumerate() {
            car_bodies[b.car].push(i);
        }
        let car_offset_m = (0..cars)
            .map(|c| {
                v.wheels
                    .iter()
                    .filter(|w| w.car == c)
                    .map(|w| w.offset_m)
                    .fold(f64::INFINITY, f64::min)
            })
            .map(|o| if o.is_finite() { o } else { 0.0 })
            .collect();
        let vehicle = VehicleState {
            cars: car_bodies
                .iter()
                .enumerate()
                .map(|(c, bodies)| CarState {
                    car: format!("car{}", c + 1),
                    x_m: 0.0,
                    bodies: bodies
                        .iter()
                        .map(|&b| {
                            let body = &v.bodies[b];
                            let pitch = body.pitch_dof.map(|_| 0.0);
                            BodyState {
                                name: body.name.clone(),
                                pitch_rad: pitch,
                                pitch_rad_per_s: pitch,
                                pitch_rad_per_s2: pitch,
                                ..BodyState::default()
                            }
                        })
                        .collect(),
                })
                .collect(),
            ..VehicleState::default()
        };
        let contact = WheelRailContact {
            wheels: v
                .wheels
                .iter()
                .map(|w| WheelContact {
                    wheel: w.name.clone(),
                    ..WheelContact::default()
                })
                .collect(),
            ..WheelRailContact::default()
        };
        let axial_setting = &model.scenario.track.axial;
        let (origin, temperature_change_c) =
            match (axial_setting.temperature_change_c, axial_setting.force_kn) {
                (Some(dt), _) => (AxialOrigin::TemperatureChange, Some(dt)),
                (None, Some(_)) => (AxialOrigin::GivenForce, None),
                (None, None) => (AxialOrigin::None, None),
            };
        let axial = AxialForce {
            origin,
            temperature_change_c,
            sign_convention: AXIAL_SIGN_CONVENTION.into(),
            ..AxialForce::default()
        };
        let layout = &model.layout;
        let nodes = layout.node_dofs.len();
        let deflection = RailDeflection {
            x_m: (0..nodes).map(|i| grid_m(layout.node_x_m(i))).collect(),
            w_m: vec![0.0; nodes],
            theta_rad: vec![0.0; nodes],
            sleeper_x_m: layout.sleepers.iter().map(|s| grid_m(s.x_m)).collect(),
            sleeper_w_m: vec![0.0; layout.sleepers.len()],
            ..RailDeflection::default()
        };
        let discrete = matches!(model.support, SupportModel::Discrete { .. });
        let probe_sleeper: Vec<Option<usize>> = model
            .scenario
            .probes
            .iter()
            .map(|p| {
                layout
                    .sleepers
                    .iter()
                    .enumerate()
                    .min_by(|a, b| (a.1.x_m - p.x_m).abs().total_cmp(&(b.1.x_m - p.x_m).abs()))
                    .map(|(i, _)| i)
            })
            .collect();
        let probes = TrackProbes {
            probes: model
                .scenario
                .probes
                .iter()
                .zip(&probe_sleeper)
                .map(|(p, s)| {
                    // which support fields a probe carries is fixed for the run
                    let sleeper = s.filter(|_| discrete);
                    let present = sleeper.map(|_| 0.0);
                    ProbeSample {
                        name: p.name.clone(),
                        x_m: p.x_m,
                        foundation_pressure_n_per_m: (!discrete).then_some(0.0),
                        sleeper_x_m: sleeper.map(|i| grid_m(layout.sleepers[i].x_m)),
                        sleeper_displacement_m: present,
                        pad_force_n: present,
                        ballast_force_n: present,
                        ..ProbeSample::default()
                    }
                })
                .collect(),
            ..TrackProbes::default()
        };
        Self {
            vehicle,
            contact,
            axial,
            deflection,
            probes,
            solver: SolverStep::default(),
            car_bodies,
            car_offset_m,
            probe_sleeper,
        }
    }

    /// Refills `/vehicle/state`; false if a value is not finite.
    pub fn fill_vehicle(&mut self, v: &StepView<'_>) -> bool {
        let (ts, t) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s);
        let m = &mut self.vehicle;
        (m.timestamp, m.t_s, m.step) = (ts, t, v.step as u64);
        let (u, vel, acc) = (&v.vehicle.u, &v.vehicle.v, &v.vehicle.a);
        let bodies = &v.model.vehicle.bodies;
        let mut finite = true;
        for ((car, idx), offset) in m
            .cars
            .iter_mut()
            .zip(&self.car_bodies)
            .zip(&self.car_offset_m)
        {
            car.x_m = v.front_x_m - offset;
            for (b, &i) in car.bodies.iter_mut().zip(idx) {
                let body = &bodies[i];
                let z = body.bounce_dof;
                b.x_m = v.front_x_m - body.offset_m;
                (b.bounce_m, b.bounce_m_per_s, b.bounce_m_per_s2) = (u[z], vel[z], acc[z]);
                finite &= u[z].is_finite() && vel[z].is_finite() && acc[z].is_finite();
                if let Some(p) = body.pitch_dof {
                    (b.pitch_rad, b.pitch_rad_per_s, b.pitch_rad_per_s2) =
                        (Some(u[p]), Some(vel[p]), Some(acc[p]));
                    finite &= u[p].is_finite() && vel[p].is_finite() && acc[p].is_finite();
                }
            }
        }
        finite
    }

    /// Refills `/contact/wheel_rail`; false if a value is not finite.
    pub fn fill_contact(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.contact;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        let mut finite = true;
        for (c, w) in m.wheels.iter_mut().zip(v.wheels) {
            c.x_m = w.x_m;
            c.force_n = w.force_n;
            c.penetration_m = w.penetration_m;
            c.rail_w_m = w.rail_w_m;
            c.irregularity_m = w.irregularity_m;
            c.wheel_z_m = w.wheel_z_m;
            c.in_contact = w.in_contact;
            finite &= [
                w.x_m,
                w.force_n,
                w.penetration_m,
                w.rail_w_m,
                w.irregularity_m,
                w.wheel_z_m,
            ]
            .iter()
            .all(|x| x.is_finite());
        }
        finite
    }

    /// Refills `/rail/axial_force`; false if the force is not finite.
    pub fn fill_axial(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.axial;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        m.force_n = v.model.rail.axial_force_n;
        m.force_n.is_finite()
    }

    /// Refills `/rail/deflection`; false if a value is not finite.
    pub fn fill_deflection(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.deflection;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        let layout = &v.model.layout;
        let u = &v.track.u;
        let mut finite = true;
        for (i, (w, th)) in m.w_m.iter_mut().zip(m.theta_rad.iter_mut()).enumerate() {
            *w = layout.node_w(u, i);
            *th = layout.node_theta(u, i);
            finite &= w.is_finite() && th.is_finite();
        }
        for (w, s) in m.sleeper_w_m.iter_mut().zip(&layout.sleepers) {
            *w = u[s.dof];
            finite &= w.is_finite();
        }
        finite
    }

    /// Refills `/track/probes`; false if a value is not finite.
    pub fn fill_probes(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.probes;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        let layout = &v.model.layout;
        let tr = v.track;
        let mut finite = true;
        for (p, sleeper) in m.probes.iter_mut().zip(&self.probe_sleeper) {
            let (w, wv) = (
                layout.rail_value_at(&tr.u, p.x_m),
                layout.rail_value_at(&tr.v, p.x_m),
            );
            p.displacement_m = w;
            p.velocity_m_per_s = wv;
            p.acceleration_m_per_s2 = layout.rail_value_at(&tr.a, p.x_m);
            finite &= w.is_finite() && wv.is_finite() && p.acceleration_m_per_s2.is_finite();
            match (&v.model.support, sleeper) {
                (
                    SupportModel::Continuous {
                        modulus_n_per_m2,
                        damping_ns_per_m2,
                    },
                    _,
                ) => {
                    let f = modulus_n_per_m2 * w + damping_ns_per_m2 * wv;
                    p.foundation_pressure_n_per_m = Some(f);
                    finite &= f.is_finite();
                }
                (
                    SupportModel::Discrete {
                        pad_stiffness_n_per_m: kp,
                        pad_damping_ns_per_m: cp,
                        ballast_stiffness_n_per_m: kb,
                        ballast_damping_ns_per_m: cb,
                        ..
                    },
                    Some(i),
                ) => {
                    let s = &layout.sleepers[*i];
                    let (ws, vs) = (tr.u[s.dof], tr.v[s.dof]);
                    let (wr, vr) = (layout.node_w(&tr.u, s.node), layout.node_w(&tr.v, s.node));
                    let pad = kp * (wr - ws) + cp * (vr - vs);
                    let ballast = kb * ws + cb * vs;
                    p.sleeper_displacement_m = Some(ws);
                    p.pad_force_n = Some(pad);
                    p.ballast_force_n = Some(ballast);
                    finite &= pad.is_finite() && ballast.is_finite() && ws.is_finite();
                }
                (SupportModel::Discrete { .. }, None) => {}
            }
        }
        finite
    }

    /// Refills `/solver/step`; false if a value is not finite.
    pub fn fill_solver(&mut self, v: &StepView<'_>) -> bool {
        let m = &mut self.solver;
        (m.timestamp, m.t_s, m.step) = (Timestamp::from_ns(time_ns(v.t_s)), v.t_s, v.step as u64);
        m.front_x_m = v.front_x_m;
        m.newton_iterations = v.newton_iterations as u64;
        m.newton_residual_n = v.newton_residual_n;
        m.separations = v.separations as u64;
        m.wheels_in_contact = v.wheels.iter().filter(|w| w.in_contact).count() as u64;
        v.front_x_m.is_finite() && v.newton_residual_n.is_finite()
    }
}
