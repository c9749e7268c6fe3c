//! `magpend paper --quick` writes every figure it lists, a caption file per figure and an index page
//! that references them (the paper's figures 2–8, 16, 17, 19, 20, and 22–25 from the synthetic demo
//! experiment), and each figure shows data: the coloured curves of a plot spread over its plot
//! area, the palette's colours covering a map.

use magpend::render::palette;
use std::process::Command;

/// What a figure's pixels show.
#[derive(Debug)]
struct Ink {
    /// Cells of an 8 × 8 grid over the image that hold ≥ 20 chromatic pixels (whose largest and
    /// smallest channels differ by more than 80: the data's colours, not the black, greys and
    /// white of axes, grid lines and text): a legend fills a few, curves across the plot many.
    cells: usize,
    /// Share of the pixels in one of the map palette's colours (period 1–4, chaotic).
    palette: f64,
    /// Distinct palette colours with ≥ 1% of the pixels each.
    palette_colours: usize,
}

impl Ink {
    fn of(img: &image::RgbImage) -> Self {
        let (w, h) = img.dimensions();
        let mut cells = [[0usize; 8]; 8];
        let colours = [
            palette::PERIOD_1,
            palette::PERIOD_2,
            palette::PERIOD_3,
            palette::PERIOD_4,
            palette::CHAOTIC,
        ];
        let mut in_palette = [0usize; 5];
        for (x, y, p) in img.enumerate_pixels() {
            let [r, g, b] = p.0;
            if r.max(g).max(b) - r.min(g).min(b) > 80 {
                cells[(y * 8 / h) as usize][(x * 8 / w) as usize] += 1;
            }
            if let Some(k) = colours.iter().position(|c| *c == p.0) {
                in_palette[k] += 1;
            }
        }
        let total = (w * h) as f64;
        Ink {
            cells: cells.iter().flatten().filter(|&&c| c >= 20).count(),
            palette: in_palette.iter().sum::<usize>() as f64 / total,
            palette_colours: in_palette
                .iter()
                .filter(|&&n| n as f64 >= 0.01 * total)
                .count(),
        }
    }

    /// Whether a plot shows its data: chromatic pixels in at least [`MIN_CELLS`] cells.
    fn plot_shows_data(&self) -> bool {
        self.cells >= MIN_CELLS
    }

    /// Whether a map shows its cells: ≥ [`MIN_PALETTE`] of the image in palette colours, at
    /// least two of them.
    fn map_shows_cells(&self) -> bool {
        self.palette >= MIN_PALETTE && self.palette_colours >= 2
    }
}

/// Cells of the 8 × 8 grid a plot's data must reach: between the at most 6 a legend box reaches
/// alone and the fewest the plots reach (measured on `paper --quick`, this machine, 2026-12-18:
/// 15 (fig06a-b, a spectrum) to 36 cells for the plots of Figs 2–8, 16a, 19 and 20).
const MIN_CELLS: usize = 10;
/// Share of a map figure in palette colours: about half the measured 55–59% (4 or 5 palette
/// colours each, Figs 16, 17 and 16a with curves; the plot area is some 60% of the image), so a
/// map with half of its cells blank or in a foreign colour fails.
const MIN_PALETTE: f64 = 0.3;

/// The panels drawn as maps (the rest are plots): Figs 16 and 17, and Fig 16a with its curves.
fn is_map(png: &str) -> bool {
    png.starts_with("fig16-") || png.starts_with("fig17-") || png == "fig16a-curves.png"
}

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
            let ink = Ink::of(&img.to_rgb8());
            eprintln!("{png}: {ink:?}");
            if is_map(png) {
                assert!(ink.map_shows_cells(), "{png} shows no map: {ink:?}");
            } else {
                assert!(ink.plot_shows_data(), "{png} shows no data: {ink:?}");
            }
            assert!(
                index.contains(&format!("src=\"{png}\"")),
                "{png} not in the index"
            );
        }
    }
}

/// The figure checks fail on a blank image and on axes with only a legend in colour.
#[test]
fn figure_checks_refuse_a_blank_figure_and_a_legend_alone() {
    let blank = image::RgbImage::from_pixel(900, 650, image::Rgb([255, 255, 255]));
    let ink = Ink::of(&blank);
    assert!(!ink.plot_shows_data() && !ink.map_shows_cells(), "{ink:?}");
    // Black axes and grey grid lines, and a legend box of 300 × 70 px with two colour swatches.
    let mut legend = blank.clone();
    for x in 0..900 {
        for y in [80, 320, 560] {
            legend.put_pixel(x, y, image::Rgb([0, 0, 0]));
            legend.put_pixel(x, y + 1, image::Rgb([200, 200, 200]));
        }
    }
    for x in 580..880 {
        for y in 50..120 {
            let c = if y < 85 { [30, 60, 200] } else { [200, 40, 30] };
            legend.put_pixel(x, y, image::Rgb(c));
        }
    }
    let ink = Ink::of(&legend);
    assert!(!ink.plot_shows_data() && !ink.map_shows_cells(), "{ink:?}");
}
