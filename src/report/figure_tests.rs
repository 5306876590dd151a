//! Tests that write every figure type to disk and inspect the files.

use super::*;
use std::path::{Path, PathBuf};

/// Width and height from a PNG's IHDR chunk, after checking the signature, the IHDR and IEND
/// chunks and every chunk's CRC (the crate has no PNG decoder of its own).
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let mut pos = 8;
    let mut chunks = Vec::new();
    while pos + 12 <= bytes.len() {
        let len = u32::from_be_bytes(bytes[pos..pos + 4].try_into().unwrap()) as usize;
        let body = &bytes[pos + 4..pos + 8 + len];
        let crc = u32::from_be_bytes(bytes[pos + 8 + len..pos + 12 + len].try_into().unwrap());
        assert_eq!(
            crc32(body),
            crc,
            "CRC of chunk {}",
            String::from_utf8_lossy(&body[..4])
        );
        chunks.push((
            String::from_utf8_lossy(&body[..4]).into_owned(),
            body[4..].to_vec(),
        ));
        pos += 12 + len;
    }
    assert_eq!(chunks.first().map(|c| c.0.as_str()), Some("IHDR"));
    assert_eq!(chunks.last().map(|c| c.0.as_str()), Some("IEND"));
    assert!(chunks.iter().any(|c| c.0 == "IDAT"));
    let ihdr = &chunks[0].1;
    (
        u32::from_be_bytes(ihdr[0..4].try_into().unwrap()),
        u32::from_be_bytes(ihdr[4..8].try_into().unwrap()),
    )
}

/// CRC-32 (ISO 3309, as used by PNG), bitwise.
fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// Checks both files of a figure and returns the SVG text.
fn check_files(paths: &[PathBuf], size: (u32, u32), texts: &[&str]) -> String {
    assert_eq!(paths.len(), 2);
    assert!(paths[0].extension().is_some_and(|e| e == "svg"));
    assert_eq!(png_size(&paths[1]), size);
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    for t in texts {
        assert!(svg.contains(t), "SVG lacks {t:?}");
    }
    let dir = paths[0].parent().unwrap();
    let temps: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(temps.is_empty(), "temporary files left: {temps:?}");
    svg
}

pub(super) fn example_line_chart() -> LineChart {
    let f = |k: f64| {
        (0..=200)
            .map(move |i| i as f64 * 0.5)
            .map(move |v| (v, (v / 30.0).sin() * (-k * v / 100.0).exp()))
    };
    let mut broken: Vec<(f64, f64)> = f(0.5).map(|(x, y)| (x, 0.8 * y - 0.1)).collect();
    broken[90] = (45.0, f64::NAN);
    LineChart {
        x_range: None,
        y_range: None,
        hlines: vec![0.0],
        ..LineChart::new(
            "Damping ratio against speed",
            "speed v (m/s)",
            "damping ratio ζ (-)",
        )
    }
    .with_series(Series::line("heave mode", f(1.0).collect()))
    .with_series(Series::line("pitch mode (gap in data)", broken))
    .with_series(Series::markers(
        "time-domain check",
        f(1.0).step_by(20).collect(),
    ))
}

pub(super) fn example_stacked() -> Stacked {
    let t: Vec<f64> = (0..=400).map(|i| i as f64 * 0.005).collect();
    let gap: Vec<(f64, f64)> = t
        .iter()
        .map(|&t| (t, 0.1 + 0.01 * (-t).exp() * (12.0 * t).cos()))
        .collect();
    let w: Vec<(f64, f64)> = t
        .iter()
        .map(|&t| (t, -0.12 * (-t).exp() * (12.0 * t).sin()))
        .collect();
    Stacked {
        title: "Release from an offset gap".into(),
        panels: vec![
            LineChart::new("", "time t (s)", "air gap (m)").with_series(Series::line("", gap)),
            LineChart {
                hlines: vec![0.0],
                ..LineChart::new("", "time t (s)", "vertical speed (m/s)")
            }
            .with_series(Series::line("", w).with_color(1)),
        ],
    }
}

pub(super) fn example_heatmap(n: usize) -> Heatmap {
    let x: Vec<f64> = (0..n)
        .map(|i| 20.0 + 480.0 * i as f64 / (n - 1) as f64)
        .collect();
    let y: Vec<f64> = (0..n)
        .map(|i| 0.05 + 0.1 * i as f64 / (n - 1) as f64)
        .collect();
    let mut z: Vec<Vec<f64>> = y
        .iter()
        .map(|&g| {
            x.iter()
                .map(|&v| {
                    0.05 * ((v - 100.0 - 2000.0 * (g - 0.05)) / 150.0).tanh()
                        + 0.01 * (v / 40.0).sin()
                })
                .collect()
        })
        .collect();
    for row in z.iter_mut().take(n / 5) {
        for v in row.iter_mut().skip(n * 4 / 5) {
            *v = f64::NAN;
        }
    }
    let critical = y
        .iter()
        .map(|&g| (100.0 + 2000.0 * (g - 0.05), g))
        .collect();
    Heatmap {
        title: "Damping ratio over speed and gap".into(),
        x_label: "speed v (m/s)".into(),
        y_label: "air gap g (m)".into(),
        colorbar_label: "ζ (-)".into(),
        x,
        y,
        z,
        contour_level: Some(0.0),
        contour_label: String::new(),
        overlays: vec![Series::line("critical speed (model)", critical).with_color(2)],
    }
}

#[test]
fn line_chart_files() {
    let dir = tempfile::tempdir().unwrap();
    let paths = example_line_chart()
        .write(&dir.path().join("line"))
        .unwrap();
    check_files(
        &paths,
        (1000, 650),
        &[
            "Damping ratio against speed",
            "speed v (m/s)",
            "damping ratio ζ (-)",
            "heave mode",
        ],
    );
}

#[test]
fn stacked_files() {
    let dir = tempfile::tempdir().unwrap();
    let fig = example_stacked();
    let paths = fig.write(&dir.path().join("stacked.v1")).unwrap();
    assert!(paths[1].ends_with("stacked.v1.png"));
    check_files(
        &paths,
        fig.size(),
        &[
            "Release from an offset gap",
            "time t (s)",
            "air gap (m)",
            "vertical speed (m/s)",
        ],
    );
}

#[test]
fn heatmap_files_and_svg_size() {
    let dir = tempfile::tempdir().unwrap();
    let paths = example_heatmap(100).write(&dir.path().join("map")).unwrap();
    let svg = check_files(
        &paths,
        (1000, 650),
        &[
            "Damping ratio over speed",
            "speed v (m/s)",
            "air gap g (m)",
            "no result",
        ],
    );
    assert!(svg.len() < 2_000_000, "SVG is {} bytes", svg.len());
}

#[test]
fn degenerate_data_does_not_panic() {
    let dir = tempfile::tempdir().unwrap();
    let charts = [
        LineChart::new("empty", "x", "y"),
        LineChart::new("empty series", "x", "y").with_series(Series::line("none", vec![])),
        LineChart::new("one point", "x", "y").with_series(Series::new(
            "p",
            vec![(1.0, 2.0)],
            SeriesKind::LineMarkers,
        )),
        LineChart::new("flat", "x", "y")
            .with_series(Series::line("c", vec![(0.0, 3.0), (1.0, 3.0)])),
        LineChart::new("all NaN", "x", "y")
            .with_series(Series::line("n", vec![(f64::NAN, f64::NAN); 3])),
        LineChart {
            x_range: Some((1.0, 1.0)),
            y_range: Some((f64::NAN, 2.0)),
            ..LineChart::new("bad ranges", "x", "y")
        },
    ];
    for (i, c) in charts.iter().enumerate() {
        let paths = c.write(&dir.path().join(format!("c{i}"))).unwrap();
        check_files(&paths, (1000, 650), &[&c.title]);
    }
    Stacked {
        title: "no panels".into(),
        panels: vec![],
    }
    .write(&dir.path().join("s"))
    .unwrap();
    let maps = [
        Heatmap {
            title: "empty map".into(),
            ..Default::default()
        },
        Heatmap {
            title: "one cell".into(),
            x: vec![1.0],
            y: vec![2.0],
            z: vec![vec![3.0]],
            contour_level: Some(3.0),
            ..Default::default()
        },
        Heatmap {
            title: "all NaN".into(),
            x: vec![1.0, 2.0],
            y: vec![1.0],
            z: vec![vec![f64::NAN; 2]],
            ..Default::default()
        },
    ];
    for (i, m) in maps.iter().enumerate() {
        m.write(&dir.path().join(format!("m{i}"))).unwrap();
    }
}

#[test]
fn bad_heatmap_shapes_are_errors() {
    let m = Heatmap {
        x: vec![1.0, 2.0],
        y: vec![1.0],
        z: vec![vec![1.0]],
        ..Default::default()
    };
    assert!(matches!(
        m.validate(),
        Err(PlotError::Shape { row: 0, got: 1, .. })
    ));
    let m = Heatmap {
        x: vec![2.0, 1.0],
        y: vec![1.0],
        z: vec![vec![1.0, 1.0]],
        ..Default::default()
    };
    assert!(matches!(
        m.validate(),
        Err(PlotError::NotAscending { axis: "x", .. })
    ));
    let dir = tempfile::tempdir().unwrap();
    assert!(m.write(&dir.path().join("bad")).is_err());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing written"
    );
}

#[test]
fn missing_directory_is_an_output_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("nope").join("fig");
    let err = example_line_chart().write(&stem).unwrap_err();
    assert!(err.to_string().contains("nope"), "{err}");
}

/// Renders one example of each figure into `examples_out/` of the crate being tested, for a
/// person to look at: `cargo test -- --ignored render_examples`.
#[test]
#[ignore]
fn render_examples() {
    let out =
        prepare_output_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("examples_out")).unwrap();
    example_line_chart().write(&out.join("line_chart")).unwrap();
    example_stacked().write(&out.join("stacked")).unwrap();
    example_heatmap(100).write(&out.join("heatmap")).unwrap();
}
