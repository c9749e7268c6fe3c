//! `magpend paper --quick` writes every figure it lists, a caption file per figure and an index page
//! that references them (issue: figures 2–8, 16, 17, 19, 20, and 22–25 from the synthetic demo experiment).

use std::process::Command;

#[test]
fn paper_quick_writes_every_listed_figure_and_the_index() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_magpend"))
        .args(["paper", "--quick", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let index = std::fs::read_to_string(dir.path().join("index.html")).unwrap();
    let figures = [
        "fig02",
        "fig03",
        "fig04",
        "fig05",
        "fig06a",
        "fig07a",
        "fig06",
        "fig07",
        "fig08",
        "fig16",
        "fig16a-curves",
        "fig17",
        "fig19",
        "fig20",
        "fig22",
        "fig23",
        "fig24",
        "fig25",
    ];
    for fig in figures {
        let caption = std::fs::read_to_string(dir.path().join(format!("{fig}.txt"))).unwrap();
        assert!(
            index.contains(&format!("<h2>{fig}</h2>")),
            "{fig} not in the index"
        );
        let panels: Vec<&str> = caption
            .lines()
            .skip(1)
            .map(|l| l.split(':').next().unwrap())
            .collect();
        assert!(!panels.is_empty(), "{fig} has no panel");
        for png in panels {
            let img = image::open(dir.path().join(png)).unwrap_or_else(|e| panic!("{png}: {e}"));
            assert!(
                img.width() > 300 && img.height() > 200,
                "{png} is too small to be a figure"
            );
            assert!(
                index.contains(&format!("src=\"{png}\"")),
                "{png} not in the index"
            );
        }
    }
}
