//! The paper's own statements, checked on the CPU f64 reference path.

use magpend::analysis::spectrum::{amplitude_spectrum, dominant_peaks};
use magpend::integrate::StepsPerPeriod;
use magpend::model::{Current, CurrentKind, Params, TorqueModel};
use magpend::trajectory::{simulate, TrajectorySpec};

/// Section 3.1, Fig 6A: at f = 3.2 Hz, I_m = 200 mA the pendulum oscillates at f/2 = 1.6 Hz.
#[test]
fn fig6a_response_at_half_the_forcing_frequency() {
    let spec = TrajectorySpec {
        model: TorqueModel::Charges,
        current: Current {
            kind: CurrentKind::Sine,
            amplitude: 0.2,
            duty: 0.5,
        },
        f: 3.2,
        ic: [0.1, 0.0],
        transient_periods: 320,
        periods: 100,
        n: StepsPerPeriod::for_frequency(3.2, 2.5e-4, 400),
    };
    let tr = simulate(&Params::paper(), &spec);
    assert!(!tr.diverged);
    let s = amplitude_spectrum(&tr.theta, tr.dt);
    let peaks = dominant_peaks(&s, 0.05, 3);
    assert!((peaks[0].freq - 1.6).abs() < 0.01, "peaks {peaks:?}");
    // Period 2: the stroboscopic points alternate between two values.
    let pc = &tr.poincare;
    let n = pc.len();
    assert!((pc[n - 1][1] - pc[n - 3][1]).abs() < 1e-4);
    assert!((pc[n - 1][1] - pc[n - 2][1]).abs() > 0.1);
}
