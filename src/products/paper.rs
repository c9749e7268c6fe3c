//! The paper's figures as `magpend paper` regenerates them: every figure the model can produce,
//! each panel made by the documented `magpend` command that makes it, with the paper's caption
//! and an index page (`figNN.png`, `figNN.txt`, `index.html`, and `runs/NAME/` per panel). The
//! panels' commands are run by the caller ([`run`] takes the runner), so this module knows their
//! arguments and outputs, not the command line.

use super::driver::{self, Dest, ProductError};
use crate::observe::{Event, Observer};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::Path;

/// One figure: the paper's number and caption, and how magpend makes each of its panels.
pub struct Figure {
    /// The paper's figure number, e.g. `fig16`.
    pub id: &'static str,
    /// The paper's caption.
    pub caption: &'static str,
    /// Its panels.
    pub panels: Vec<Panel>,
}

/// One panel: a magpend command and the file of its output directory that is the panel.
pub struct Panel {
    /// The panel's name (its PNG is `NAME.png`, its run directory `runs/NAME`).
    pub name: String,
    /// The `magpend` arguments that make it (without `--out`).
    pub args: Vec<String>,
    /// The file of the run directory that is the panel.
    pub file: &'static str,
}

fn panel(name: &str, args: &str, file: &'static str) -> Panel {
    Panel {
        name: name.to_string(),
        args: args.split_whitespace().map(str::to_string).collect(),
        file,
    }
}

/// In a panel's arguments, the folder of the panels' run directories (`runs/`): a panel made from
/// another panel's outputs names them `{runs}/NAME/...`; panels run in order.
pub const RUNS: &str = "{runs}";

/// Runs per cell of the full Figs 16/17 maps (their uncertain cells hatched).
pub const FULL_ENSEMBLE: u32 = 8;

/// The figures, at full (256×256 maps of [`FULL_ENSEMBLE`] runs per cell with the uncertain cells
/// hatched, 200-point curves) or quick resolution, maps on `backend`.
pub fn figures(full: bool, backend: &str) -> Vec<Figure> {
    let n = if full { 256 } else { 32 };
    let im_points = if full { 200 } else { 40 };
    let ensemble = if full {
        format!(" --ensemble {FULL_ENSEMBLE}")
    } else {
        String::new()
    };
    let map = |model: &str, current: &str| {
        format!("map --model {model} --current {current} --f 0.2:10:{n} --im 0:5:{n} --backend {backend}{ensemble} --quiet")
    };
    let sim = |rest: &str| format!("simulate --periods 60 {rest}");
    let hb = |rest: &str| format!("hb --im-range 0.01:1:{im_points} --simulate {rest}");
    vec![
        Figure {
            id: "fig02",
            caption: "(a) Shape of the torque Γ1 and (b) shape of the torque Γ2, both obtained for 1 A of the coil current.",
            panels: vec![panel("fig02", "statics --torque-current 1", "torque.png")],
        },
        Figure {
            id: "fig03",
            caption: "Equilibrium points of the system obtained using the first model (a) and the second model (b).",
            panels: vec![panel("fig03", "statics", "equilibria.png")],
        },
        Figure {
            id: "fig04",
            caption: "Nature of the equilibrium points calculated using the first model (a) and the second model (b): real parts of the eigenvalues of the trivial root θ = 0 and of the opposite roots.",
            panels: vec![panel("fig04", "statics", "eigenvalues.png")],
        },
        Figure {
            id: "fig05",
            caption: "Shape of the monostable (a) and the bistable (b) potential.",
            panels: vec![panel("fig05", "statics --potential-currents -0.5,0,0.2,0.5", "potential.png")],
        },
        Figure {
            id: "fig06a",
            caption: "(a) Phase portrait of the system obtained for f = 3.2 Hz and I_m = 200 mA. (b) Corresponding frequency spectrum of angular displacement.",
            panels: vec![
                panel("fig06a-a", &sim("--f 3.2 --im 0.2"), "phase.png"),
                panel("fig06a-b", &sim("--f 3.2 --im 0.2"), "spectrum.png"),
            ],
        },
        Figure {
            id: "fig07a",
            caption: "(a) Phase portrait of the system obtained for f = 3.2 Hz and I_m = 500 mA. (b) Corresponding frequency spectrum of angular displacement.",
            panels: vec![
                panel("fig07a-a", &sim("--f 3.2 --im 0.5"), "phase.png"),
                panel("fig07a-b", &sim("--f 3.2 --im 0.5"), "spectrum.png"),
            ],
        },
        Figure {
            id: "fig06",
            caption: "Amplitude θm versus the magnitude I_m of the current for (a) f = 1.1 Hz and (b) f = 3.2 Hz: analytical (harmonic balance) and numerical results (here model charges).",
            panels: vec![
                panel("fig06-a", &hb("--f 1.1"), "hb.png"),
                panel("fig06-b", &hb("--f 3.2"), "hb.png"),
            ],
        },
        Figure {
            id: "fig07",
            caption: "Phase portraits of the pendulum computed for f = 1.1 Hz and I_m = 550 mA, obtained using the first model (a) and the second model (b).",
            panels: vec![
                panel("fig07-a", &sim("--f 1.1 --im 0.55 --model charges"), "phase.png"),
                panel("fig07-b", &sim("--f 1.1 --im 0.55 --model fitted"), "phase.png"),
            ],
        },
        Figure {
            id: "fig08",
            caption: "Phase portraits of the pendulum computed for f = 3.2 Hz and I_m = 550 mA, obtained using the first model (a) and the second model (b).",
            panels: vec![
                panel("fig08-a", &sim("--f 3.2 --im 0.55 --model charges"), "phase.png"),
                panel("fig08-b", &sim("--f 3.2 --im 0.55 --model fitted"), "phase.png"),
            ],
        },
        Figure {
            id: "fig16",
            caption: "Two-parameter bifurcation diagram in the plane (f, I_m) with a sinusoidal current source, obtained using the first model (a) and the second model (b).",
            panels: vec![
                panel("fig16-a", &map("charges", "sine"), "figure.png"),
                panel("fig16-b", &map("fitted", "sine"), "figure.png"),
            ],
        },
        Figure {
            id: "fig16a-curves",
            caption: "Not in the paper: the plane of Fig 16a with the period-doubling curves that bound its period-1 tongue, traced in (f, I_m) by two-parameter continuation from the period doublings that `continue` finds along f at I_m = 1.5 A, and drawn over the map (period doubling dashed; folds, where there are any, solid).",
            panels: vec![
                panel("fig16a-curves-continue", "continue --axis f:2:4 --im 1.5 --from 0.1,0 --start 3.3", "branch.png"),
                panel("fig16a-curves-trace", "curves --from {runs}/fig16a-curves-continue/bifurcations.json --box 2:4:0:2 --max-points 300 --quiet", "curves.png"),
                panel("fig16a-curves", "overlay {runs}/fig16-a {runs}/fig16a-curves-trace/curves.json", "figure.png"),
            ],
        },
        Figure {
            id: "fig17",
            caption: "Two-parameter bifurcation diagram in the plane (f, I_m) with a square current source, obtained using the first model (a) and the second model (b).",
            panels: vec![
                panel("fig17-a", &map("charges", "square"), "figure.png"),
                panel("fig17-b", &map("fitted", "square"), "figure.png"),
            ],
        },
        Figure {
            id: "fig19",
            caption: "Amplitude θm and average value θ0 versus the magnitude I_m of the square current for (a) f = 1.3 Hz and (b) f = 3.2 Hz: analytical results (eqs 122–127) and simulation (model charges).",
            panels: vec![
                panel("fig19-a", &hb("--current square --f 1.3"), "hb.png"),
                panel("fig19-b", &hb("--current square --f 3.2"), "hb.png"),
            ],
        },
        Figure {
            id: "fig20",
            caption: "(a) Phase portrait for f = 1.3 Hz and I_m = 300 mA (square current). (b) f = 3.2 Hz and I_m = 170 mA from two initial conditions: (θ(0) = −0.3 rad, θ'(0) = 0.5 rad/s) and (θ(0) = 0.3 rad, θ'(0) = −0.5 rad/s); magpend draws one panel per initial condition.",
            panels: vec![
                panel("fig20-a", &sim("--current square --f 1.3 --im 0.3"), "phase.png"),
                panel("fig20-b1", &sim("--current square --f 3.2 --im 0.17 --ic -0.3,0.5"), "phase.png"),
                panel("fig20-b2", &sim("--current square --f 3.2 --im 0.17 --ic 0.3,-0.5"), "phase.png"),
            ],
        },
    ]
    .into_iter()
    .chain(rig_figures(full))
    .collect()
}

/// The demo experiment (SYNTHETIC records, not measured) that Figs 22–25 compare the models with.
pub const DEMO_EXPERIMENT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/experiment-demo/experiment.toml"
);

/// Figs 22–25 (Section 5): the demo experiment's SYNTHETIC records beside the models with
/// Table 1, one `compare` run per panel (`--records` picks the panel's record).
fn rig_figures(full: bool) -> Vec<Figure> {
    // Quick: up-sweeps of 11 points, each at most 40 s.
    let (step, time) = if full { ("0.02", "100") } else { ("0.2", "40") };
    let cmp = |name: &str, record: &str, file: &'static str| Panel {
        name: name.to_string(),
        args: [
            "compare",
            DEMO_EXPERIMENT,
            "--records",
            record,
            "--sweep-step",
            step,
            "--sweep-max-time",
            time,
            "--quiet",
        ]
        .map(str::to_string)
        .to_vec(),
        file,
    };
    /// A caption of Section 5 with the note that its data are synthetic.
    macro_rules! caption {
        ($paper:literal) => {
            concat!($paper, " SYNTHETIC DATA, NOT MEASURED: the brown curves and points are the demo experiment of assets/experiment-demo, made by an independent integrator (Dormand–Prince 5(4)) with model charges and a parameter set other than Table 1, quantised to 0.36°; black and blue are models charges and fitted with Table 1.")
        };
    }
    vec![
        Figure {
            id: "fig22",
            caption: caption!("Phase portraits with a sinusoidal current: (a) I_m = 230 mA, f = 3.2 Hz; (b) 500 mA, 3.2 Hz; (c) 550 mA, 1.1 Hz; each record beside models charges (black) and fitted (blue)."),
            panels: vec![
                cmp("fig22-a", "sine-3.2Hz-230mA", "compare-sine-3.2Hz-230mA.png"),
                cmp("fig22-b", "sine-3.2Hz-500mA", "compare-sine-3.2Hz-500mA.png"),
                cmp("fig22-c", "sine-1.1Hz-550mA", "compare-sine-1.1Hz-550mA.png"),
            ],
        },
        Figure {
            id: "fig23",
            caption: caption!("Amplitude θm versus I_m of the sinusoidal current at (a) f = 1.1 Hz and (b) f = 3.2 Hz: the record's up-sweep (points) over the models' simulated up-sweeps."),
            panels: vec![
                cmp("fig23-a", "upsweep-sine-1.1Hz", "compare-upsweep-sine-1.1Hz.png"),
                cmp("fig23-b", "upsweep-sine-3.2Hz", "compare-upsweep-sine-3.2Hz.png"),
            ],
        },
        Figure {
            id: "fig24",
            caption: caption!("Phase portraits with a square current: (a) I_m = 300 mA, f = 1.3 Hz; (b) 170 mA, 3.2 Hz from (0.3 rad, −0.5 rad/s) and (c) from (−0.3 rad, 0.5 rad/s): the two coexisting one-sided orbits."),
            panels: vec![
                cmp("fig24-a", "square-1.3Hz-300mA", "compare-square-1.3Hz-300mA.png"),
                cmp("fig24-b", "square-3.2Hz-170mA-a", "compare-square-3.2Hz-170mA-a.png"),
                cmp("fig24-c", "square-3.2Hz-170mA-b", "compare-square-3.2Hz-170mA-b.png"),
            ],
        },
        Figure {
            id: "fig25",
            caption: caption!("Amplitude θm versus I_m of the square current at (a) f = 1.3 Hz and (b) f = 3.2 Hz: the record's up-sweep (points) over the models' simulated up-sweeps."),
            panels: vec![
                cmp("fig25-a", "upsweep-square-1.3Hz", "compare-upsweep-square-1.3Hz.png"),
                cmp("fig25-b", "upsweep-square-3.2Hz", "compare-upsweep-square-3.2Hz.png"),
            ],
        },
    ]
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// What `magpend paper` makes (the settings of its folder, too).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PaperSpec {
    /// High resolution (256×256 maps of [`FULL_ENSEMBLE`] runs per cell, 200-point curves)
    /// instead of the quick one.
    pub full: bool,
    /// Backend of the maps (`magpend map --backend`): `auto`, `cpu` or `gpu`.
    pub backend: String,
}

/// `magpend paper`: checks the backend, claims `dest.dir` for `paper` and makes every figure
/// there: `run_panel(args, dir)` runs one panel's `magpend` arguments with outputs into `dir`;
/// each figure is announced to `observer` ([`Event::Note`]), which is asked for a stop between
/// figures.
///
/// No plan and no engine: each panel is a command of its own (run by the caller, which knows the
/// command line), whose run checks its own cost and claims its own folder under `runs/`.
pub fn run(
    spec: &PaperSpec,
    dest: &Dest<'_>,
    observer: &dyn Observer,
    run_panel: &dyn Fn(&[String], &Path) -> Result<()>,
) -> Result<(), ProductError> {
    use crate::choice::Choice;
    use crate::engine::select::Backend;
    if Backend::from_name(&spec.backend).is_none() {
        let names: Vec<&str> = Backend::ALL.iter().map(|b| b.name()).collect();
        return Err(ProductError::invalid(format!(
            "--backend '{}' is not a backend: expected one of {}",
            crate::text::truncate(&spec.backend, 40),
            names.join(", ")
        )));
    }
    let claimed = driver::claim(dest, "paper", &driver::settings_of(spec))?;
    write(dest.dir, spec, observer, run_panel).map_err(|e| match e.downcast::<ProductError>() {
        Ok(interrupted) => interrupted,
        Err(e) => ProductError::Failed(e),
    })?;
    claimed.finish()?;
    Ok(())
}

/// Makes every figure of `spec` into `out`.
fn write(
    out: &Path,
    spec: &PaperSpec,
    observer: &dyn Observer,
    run_panel: &dyn Fn(&[String], &Path) -> Result<()>,
) -> Result<()> {
    let full = spec.full;
    let figures = figures(full, &spec.backend);
    let total = figures.len();
    let work = out.join("runs");
    let mode = if full { "full" } else { "quick" };
    let mut html = String::new();
    writeln!(
            html,
            "<!doctype html><html><head><meta charset=\"utf-8\"><title>magpend: figures of Nana et al. (MSSP 2024)</title>\
             <style>body{{font-family:sans-serif;max-width:1100px;margin:auto}}img{{max-width:49%;border:1px solid #ccc}}\
             code{{background:#f4f4f4}}</style></head><body><h1>Figures of Nana et al. (2024) regenerated by magpend {}</h1>\
             <p>Mode: {mode}. Each panel is the output of the command shown; its full settings are in <code>runs/NAME/meta.json</code>.</p>",
            env!("CARGO_PKG_VERSION")
        )?;
    for (done, fig) in figures.into_iter().enumerate() {
        if observer.stop_requested() {
            return Err(ProductError::Interrupted {
                done,
                total,
                unit: "figures",
            }
            .into());
        }
        observer.event(&Event::Note {
            text: &format!("{}: {} panel(s)", fig.id, fig.panels.len()),
        });
        writeln!(html, "<h2>{}</h2><p>{}</p>", fig.id, escape(fig.caption))?;
        let mut caption = format!("{}: {}\n", fig.id, fig.caption);
        for p in &fig.panels {
            let dir = work.join(&p.name);
            // A panel made from another panel's run names it as {runs}/NAME.
            let args: Vec<String> = p
                .args
                .iter()
                .map(|a| a.replace(RUNS, &work.display().to_string()))
                .collect();
            run_panel(&args, &dir)
                .with_context(|| format!("{} (magpend {})", p.name, args.join(" ")))?;
            let png = format!("{}.png", p.name);
            std::fs::copy(dir.join(p.file), out.join(&png))
                .with_context(|| format!("copying {} of {}", p.file, p.name))?;
            let command = format!(
                "magpend {} --out runs/{}",
                p.args.join(" ").replace(RUNS, "runs"),
                p.name
            );
            writeln!(caption, "{png}: {command}")?;
            writeln!(html, "<figure style=\"display:inline-block;width:49%;margin:0\"><img src=\"{png}\" style=\"max-width:100%\"><figcaption><code>{}</code></figcaption></figure>", escape(&command))?;
        }
        crate::io::atomic::write_atomic(&out.join(format!("{}.txt", fig.id)), caption.as_bytes())?;
    }
    writeln!(html, "</body></html>")?;
    crate::io::atomic::write_atomic(&out.join("index.html"), html.as_bytes())?;
    Ok(())
}
