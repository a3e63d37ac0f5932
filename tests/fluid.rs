//! Solver-core verification: each check compares against an exact answer with a stated
//! tolerance (see `ibsweep::verify::fluid`), the same checks `ibsweep verify` prints.

use ibsweep::verify::fluid;

fn assert_check(c: ibsweep::verify::Check) {
    assert!(c.pass(), "{c}");
}

#[test]
fn poisson_solver_inverts_its_operator_with_singular_mode() {
    assert_check(fluid::poisson_inverse());
}

#[test]
fn helmholtz_solvers_invert_their_operators() {
    assert_check(fluid::helmholtz_inverse());
}

#[test]
fn couette_is_exact_at_steady_state() {
    assert_check(fluid::couette_steady());
}

#[test]
fn poiseuille_is_exact_at_steady_state() {
    assert_check(fluid::poiseuille_steady(1.0));
    assert_check(fluid::poiseuille_steady(0.1));
}

#[test]
fn oscillatory_channel_is_second_order_in_time() {
    assert_check(fluid::oscillatory_time_order());
}

#[test]
fn oscillatory_channel_is_second_order_in_space() {
    assert_check(fluid::oscillatory_space_order());
}

#[test]
fn divergence_stays_at_round_off_every_step() {
    assert_check(fluid::divergence_every_step());
}

#[test]
fn navier_stokes_step_is_second_order_in_time() {
    assert_check(fluid::ns2d_time_order());
}
