//! The run loop (`ibsweep::sim::Run`): its stop rule, schedules, stop request, callbacks that
//! stop a run, and the stability guard as the first callback.

use ibsweep::error::Instability;
use ibsweep::sim::{Action, Context, End, Run, Schedule, Simulation, from_fn};
use std::sync::atomic::{AtomicBool, Ordering};

fn small(sets: &[&str]) -> Simulation {
    let mut p = ibsweep::scene::scene("tethered_filament").unwrap().defaults;
    let mut all: Vec<String> = ["nx=32", "ny=8", "N=8", "dt=1e-4", "t_end=0.001"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    all.extend(sets.iter().map(|s| s.to_string()));
    p.apply_text(&all).unwrap();
    ibsweep::scene::build("tethered_filament", &p).unwrap().sim
}

/// Steps end at the stop iteration, schedules fire on their steps, finalize sees the end.
#[test]
fn runs_to_the_stop_iteration_and_calls_on_schedule() {
    let mut sim = small(&[]);
    let mut seen: Vec<u64> = Vec::new();
    let mut run = Run::new(10);
    run.add(
        Schedule::Any(vec![Schedule::Iterations(4), Schedule::Last]),
        from_fn(|s: &Simulation, seen: &mut Vec<u64>, _: &mut Context| {
            seen.push(s.steps);
            Ok(Action::Continue)
        }),
    );
    let r = run.run(&mut sim, &mut seen).unwrap();
    assert!(matches!(r.end, End::Finished), "{:?}", r.end);
    assert_eq!((sim.steps, r.steps_taken), (10, 10));
    assert_eq!(seen, vec![4, 8, 10]);
    assert!(r.max_length_error > 0.0 && r.max_length_error < 0.01);
    // resuming a finished run takes no step
    let r = run.run(&mut sim, &mut seen).unwrap();
    assert_eq!(r.steps_taken, 0);
}

/// A stop request is honoured before the next step; a callback can stop the run too.
#[test]
fn stops_on_request_and_on_a_callback() {
    let flag = AtomicBool::new(false);
    let mut sim = small(&[]);
    let mut run = Run::new(50).with_stop_flag(&flag);
    run.add(
        Schedule::Steps(vec![3]),
        from_fn(|_: &Simulation, _: &mut (), _: &mut Context| {
            flag.store(true, Ordering::Relaxed);
            Ok(Action::Continue)
        }),
    );
    let r = run.run(&mut sim, &mut ()).unwrap();
    assert!(matches!(r.end, End::Requested));
    assert_eq!(sim.steps, 3);

    let mut sim = small(&[]);
    let mut run = Run::new(50);
    run.add(
        Schedule::Steps(vec![2]),
        from_fn(|s: &Simulation, _: &mut (), _: &mut Context| {
            Ok(Action::Stop(End::Unstable(Instability::NonFinite {
                quantity: "test".into(),
                step: s.steps,
                time: s.time(),
                dt: s.dt,
            })))
        }),
    );
    let r = run.run(&mut sim, &mut ()).unwrap();
    assert!(matches!(r.end, End::Unstable(_)));
    assert_eq!(sim.steps, 2);
}

/// The guard stops a run whose length error passes its bound.
#[test]
fn the_guard_stops_past_the_length_error_bound() {
    let mut sim = small(&["length_error_max=1e-9"]);
    let r = Run::new(50).run(&mut sim, &mut ()).unwrap();
    match r.end {
        End::Unstable(Instability::LengthError { step, .. }) => assert_eq!(step, 1),
        other => panic!("{other:?}"),
    }
    let mut sim = small(&["length_error_max=1e-9"]);
    let mut run: Run<'_, ()> = Run::new(50).guard_initial_state();
    // the straight initial filament has no length error: the initial check passes
    assert!(run.run(&mut sim, &mut ()).is_ok());
}

/// Past its wall-time limit a run stops before the next step (a zero limit: before the first).
#[test]
fn stops_at_the_wall_time_limit() {
    let mut sim = small(&[]);
    let r = Run::new(50)
        .with_wall_time_limit(std::time::Duration::ZERO)
        .run(&mut sim, &mut ())
        .unwrap();
    assert!(matches!(r.end, End::WallTime), "{:?}", r.end);
    assert_eq!((sim.steps, r.steps_taken), (0, 0));
}
