//! The pictures' paths on any problem file: the drawing with each option, the solution sheets,
//! a short sweep of each parameter, V along each coordinate, and their plots. Whatever the
//! input, an SVG that parses, a result or a typed error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use virtwork::draw::{DrawOptions, Fbd};
use virtwork::sheet::{sheet, SheetFormat};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(problem) = virtwork::Problem::from_json(text) else { return };
    let flags = data.last().copied().unwrap_or(0);
    let Ok(s) = problem.solve() else { return };
    let coordinate = s.coordinates.keys().next().cloned();
    let body = s.poses.keys().next().cloned();
    let opts = DrawOptions {
        reactions: flags & 1 != 0,
        fbd: match flags % 3 {
            1 => Some(Fbd::All),
            2 => body.map(Fbd::Body),
            _ => None,
        },
        displacements: if flags & 2 != 0 { coordinate.clone() } else { None },
    };
    if let Ok(d) = problem.draw(&s, &opts) {
        assert!(d.svg.starts_with("<?xml") && d.svg.ends_with("</svg>\n"));
        assert!(d.view.scale.is_finite() && d.view.scale > 0.0);
    }
    if let Ok(o) = problem.report_options(&[]) {
        for f in [SheetFormat::Markdown, SheetFormat::Latex, SheetFormat::Html] {
            let _ = sheet(&s, &o, f, None);
        }
    }
    if flags & 4 != 0 {
        let names: Vec<String> = problem.parameter_names().iter().map(|n| n.to_string()).collect();
        if let (Some(n), Ok(values)) = (names.first(), problem.parameter_values()) {
            let v = values[0];
            if let Ok(path) = problem.sweep(n, v * 0.5 - 1.0, v * 1.5 + 1.0, 4) {
                let _ = path.csv();
                let _ = virtwork::plot::sweep_svg(&path);
            }
        }
    }
    if flags & 8 != 0 {
        if let Some(c) = &coordinate {
            if let Ok(e) = problem.energy(c, None, 24) {
                let _ = e.csv();
                let _ = virtwork::plot::energy_svg(&e);
            }
        }
    }
});
