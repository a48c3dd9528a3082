//! Pictures: drawings rendered by a real renderer (resvg) and checked pixel by pixel against
//! the model's positions; sweeps checked against closed forms; the sheets' numbers against the
//! JSON; bad input.

mod common;

use common::{close, problem, BUNDLED};
use resvg::{tiny_skia, usvg};
use std::process::Command;
use virtwork::draw::{DrawOptions, Fbd};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_virtwork"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn render(svg: &str) -> tiny_skia::Pixmap {
    let tree = usvg::Tree::from_str(svg, &usvg::Options::default()).expect("the SVG parses");
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).expect("a pixmap");
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap
}

/// The colour at a pixel, as (r, g, b).
fn rgb(p: &tiny_skia::Pixmap, at: [f64; 2]) -> (u8, u8, u8) {
    let c = p
        .pixel(at[0].round() as u32, at[1].round() as u32)
        .unwrap_or_else(|| panic!("pixel {at:?} is outside the picture"));
    (c.red(), c.green(), c.blue())
}

fn is_load_red(c: (u8, u8, u8)) -> bool {
    c.0 > 150 && c.1 < 90 && c.2 < 90
}

fn is_body_grey(c: (u8, u8, u8)) -> bool {
    (60..=90).contains(&c.0) && (60..=90).contains(&c.1) && (60..=90).contains(&c.2)
}

#[test]
fn every_bundled_drawing_parses_renders_and_names_its_parts() {
    for name in BUNDLED {
        let p = problem(name);
        let s = p.solve().unwrap();
        for opts in [
            DrawOptions::default(),
            DrawOptions {
                reactions: true,
                ..Default::default()
            },
            DrawOptions {
                fbd: Some(Fbd::All),
                ..Default::default()
            },
            DrawOptions {
                displacements: s.generalized_forces.keys().next().cloned(),
                ..Default::default()
            },
        ] {
            let d = p.draw(&s, &opts).unwrap();
            let doc = usvg::roxmltree::Document::parse(&d.svg)
                .unwrap_or_else(|e| panic!("{name}: not XML: {e}"));
            let named = |class: &str, n: &str| {
                doc.descendants().any(|e| {
                    e.attribute("class")
                        .is_some_and(|c| c.split(' ').any(|w| w == class))
                        && e.attribute("data-name") == Some(n)
                })
            };
            for b in s.poses.keys() {
                assert!(named("body", b), "{name}: no body {b} in the drawing");
            }
            if opts.fbd.is_none() {
                for j in s.cross_check.reactions.keys() {
                    assert!(named("joint", j), "{name}: no joint {j} in the drawing");
                }
                for c in s.coordinates.keys() {
                    assert!(named("coordinate", c), "{name}: no coordinate {c}");
                }
            } else {
                for b in s.poses.keys() {
                    assert!(named("fbd", b), "{name}: no free body {b}");
                }
            }
            // not blank: a good part of the picture is drawn
            let pix = render(&d.svg);
            let inked = pix
                .pixels()
                .iter()
                .filter(|c| c.red() < 200 || c.green() < 200 || c.blue() < 200)
                .count();
            assert!(
                inked > 500,
                "{name}: only {inked} pixels drawn with {opts:?}"
            );
        }
    }
}

#[test]
fn the_force_arrow_ends_at_its_point_and_the_bars_lie_where_their_poses_say() {
    let p = problem("tethered_cart.json");
    let s = p.solve().unwrap();
    let d = p.draw(&s, &DrawOptions::default()).unwrap();
    let pix = render(&d.svg);
    // F = 100 acts downward at OB's end: (l cos θ, l sin θ) with l = 1, θ = 30°
    let (l, th) = (1.0f64, 30f64.to_radians());
    let b = [l * th.cos(), l * th.sin()];
    let tip = d.view.to_pixel(b);
    // just above the tip, inside the arrow head, and along the shaft
    for up in [4.0, 9.0, 30.0, 60.0] {
        let c = rgb(&pix, [tip[0], tip[1] - up]);
        assert!(is_load_red(c), "{up} px above B: {c:?}, not the load's red");
    }
    // the arrow does not go past its point: below B along the same line is not red
    let below = rgb(&pix, [tip[0], tip[1] + 14.0]);
    assert!(!is_load_red(below), "the arrow runs past B: {below:?}");
    // each bar is drawn along its pose: sample points a quarter and three quarters along
    for (name, pose) in &s.poses {
        if name == "cart" {
            continue;
        }
        for t in [0.3, 0.7] {
            let at = [
                pose.x + t * l * pose.angle.cos(),
                pose.y + t * l * pose.angle.sin(),
            ];
            let c = rgb(&pix, d.view.to_pixel(at));
            assert!(is_body_grey(c), "{name} at {t}: {c:?}, not the bar's grey");
        }
    }
}

#[test]
fn the_readme_drawing_is_regenerated_and_current() {
    let p = problem("tethered_cart.json");
    let s = p.solve().unwrap();
    let opts = DrawOptions {
        reactions: true,
        ..Default::default()
    };
    let svg = p.draw(&s, &opts).unwrap().svg;
    let path = format!(
        "{}/tests/drawings/tethered_cart.svg",
        env!("CARGO_MANIFEST_DIR")
    );
    let before = std::fs::read_to_string(&path).unwrap_or_default();
    if before != svg {
        std::fs::write(&path, &svg).unwrap();
    }
    // not assert_eq: the two documents are long, the message says what to do
    assert!(
        before == svg,
        "{path} was stale and has been regenerated: commit it"
    );
}

/// Runs the CLI; returns (status, stdout, stderr).
fn run(args: &[&str]) -> (i32, String, String) {
    let out = bin().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// CSV rows as maps from the header's names.
fn csv(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            // the error column may be quoted with commas inside: the others are not
            let cells: Vec<&str> = l.splitn(header.len(), ',').collect();
            header
                .iter()
                .zip(cells)
                .map(|(h, c)| (h.to_string(), c.to_string()))
                .collect()
        })
        .collect()
}

#[test]
fn the_tethered_carts_sweep_is_f_over_2_tan_theta_and_stops_at_the_toggle() {
    let (code, out, err) = run(&[
        "sweep",
        "problems/tethered_cart.json",
        "--param",
        "theta=10 deg..80 deg",
        "--steps",
        "14",
        "--csv",
    ]);
    assert_eq!(code, 0, "{err}");
    let rows = csv(&out);
    assert_eq!(rows.len(), 15);
    for r in &rows {
        let th: f64 = r["theta"].parse().unwrap();
        let got: f64 = r["R"].parse().unwrap();
        close("R over theta", got, 100.0 / (2.0 * th.tan()), 1e-10);
        assert_eq!(r["branch"], "0");
    }
    // across θ = 0 the links are straight: the branch stops there and goes on past it
    let (code, out, err) = run(&[
        "sweep",
        "problems/tethered_cart.json",
        "--param",
        "theta=-50 deg..55 deg",
        "--steps",
        "7",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let events = v["events"].as_array().unwrap();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0]["kind"], "singular");
    assert!(events[0]["at"].as_f64().unwrap().abs() < 1e-6);
    for r in v["rows"].as_array().unwrap() {
        let th = r["value"].as_f64().unwrap();
        let got = r["unknowns"]["R"].as_f64().unwrap();
        close("R past the toggle", got, 100.0 / (2.0 * th.tan()), 1e-10);
        assert_eq!(r["branch"].as_u64().unwrap(), u64::from(th > 0.0));
    }
}

#[test]
fn the_slider_cranks_sweep_passes_the_dead_centre_as_a_new_branch() {
    let p = problem("slider_crank.json");
    let path = p
        .sweep("theta", 20f64.to_radians(), 340f64.to_radians(), 32)
        .unwrap();
    let (m, r, l) = (50.0f64, 0.1f64, 0.35f64);
    for row in &path.rows {
        let th = row.value;
        if row.error.is_some() {
            // a step on the dead centre itself: no finite P
            assert!(
                (th - std::f64::consts::PI).abs() < 1e-12,
                "no answer at {th}"
            );
            continue;
        }
        let root = (l * l - r * r * th.sin().powi(2)).sqrt();
        let want = m / (r * th.sin() * (1.0 + r * th.cos() / root));
        close("P over theta", row.unknowns["P"], want, 1e-9);
        assert_eq!(row.branch, usize::from(th > std::f64::consts::PI));
    }
    let singular: Vec<_> = path
        .events
        .iter()
        .filter(|e| e.kind == virtwork::sweep::EventKind::Singular)
        .collect();
    assert_eq!(singular.len(), 1, "{:?}", path.events);
    assert!((singular[0].at - std::f64::consts::PI).abs() < 1e-6);
}

/// The four-bar's rocker tip C by circle intersection (the closed form): `side` +1 or −1 picks
/// the assembly branch.
fn four_bar_c(th: f64, side: f64) -> [f64; 2] {
    let (a, b, c, d) = (1.0f64, 2.2f64, 1.8f64, 2.0f64);
    let bp = [a * th.cos(), a * th.sin()];
    let dp = [d, 0.0];
    let e = [dp[0] - bp[0], dp[1] - bp[1]];
    let dist = e[0].hypot(e[1]);
    let along = (b * b - c * c + dist * dist) / (2.0 * dist);
    let h = (b * b - along * along).sqrt();
    let u = [e[0] / dist, e[1] / dist];
    [
        bp[0] + along * u[0] - side * h * u[1],
        bp[1] + along * u[1] + side * h * u[0],
    ]
}

#[test]
fn the_four_bars_two_branches_follow_their_closed_forms() {
    let fixture = "tests/fixtures/four_bar_couple.json";
    for (phi0, beta0, side) in [("100 deg", "10 deg", 1.0), ("-60 deg", "60 deg", -1.0)] {
        let (code, out, err) = run(&[
            "sweep",
            fixture,
            "--param",
            "theta=0 deg..360 deg",
            "--steps",
            "36",
            "--set",
            &format!("phi0={phi0}"),
            "--set",
            &format!("beta0={beta0}"),
            "--csv",
        ]);
        assert_eq!(code, 0, "{err}");
        let rows = csv(&out);
        assert_eq!(rows.len(), 37);
        for r in &rows {
            let th: f64 = r["theta"].parse().unwrap();
            // δW = M δθ − F δy_C = 0: M = F dy_C/dθ, the derivative of the closed form
            let h = 1e-6;
            let dy = (four_bar_c(th + h, side)[1] - four_bar_c(th - h, side)[1]) / (2.0 * h);
            let got: f64 = r["M"].parse().unwrap();
            let want = 10.0 * dy;
            assert!(
                (got - want).abs() < 1e-6 * want.abs().max(1.0),
                "branch {side}, theta {th}: M = {got}, closed form {want}"
            );
            assert_eq!(r["branch"], "0", "the sweep left its branch at {th}");
        }
    }
}

#[test]
fn the_rods_energy_has_its_minimum_and_maximum_where_tan_theta_is_2p_over_w() {
    let (code, out, err) = run(&[
        "energy",
        "problems/rod_pivot.json",
        "--coordinate",
        "theta",
        "--range",
        "-90 deg..270 deg",
        "--steps",
        "180",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let ext = v["extrema"].as_array().unwrap();
    assert_eq!(ext.len(), 2, "{ext:?}");
    // W = 10, P = 5: tan θ = 2P/W = 1
    let q = std::f64::consts::FRAC_PI_4;
    assert_eq!(ext[0]["kind"], "minimum");
    // where the exact slope dV/dq changes sign: to the last bits
    assert!((ext[0]["value"].as_f64().unwrap() - q).abs() < 1e-12);
    assert_eq!(ext[1]["kind"], "maximum");
    assert!((ext[1]["value"].as_f64().unwrap() - (q + std::f64::consts::PI)).abs() < 1e-12);
}

#[test]
fn the_sheets_tables_carry_the_jsons_numbers() {
    for name in [
        "tethered_cart.json",
        "cart_pendulum.json",
        "roof_truss.json",
    ] {
        let file = format!("problems/{name}");
        let (_, json, _) = run(&["solve", &file, "--json"]);
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        let (_, md, _) = run(&["solve", &file, "--format", "md"]);
        let (_, tex, _) = run(&["solve", &file, "--format", "tex"]);
        let (_, html, _) = run(&["solve", &file, "--format", "html"]);
        // every unknown's row, and every load's term in every Q_j
        let md_cells = |key: &str| -> Vec<Vec<String>> {
            md.lines()
                .filter(|l| l.starts_with(&format!("| {key} |")))
                .map(|l| {
                    l.trim_matches('|')
                        .split(" | ")
                        .map(|c| c.trim().to_string())
                        .collect()
                })
                .collect()
        };
        let tex_cells = |key: &str| -> Vec<Vec<String>> {
            tex.lines()
                .filter(|l| l.starts_with(&format!("{key} & ")))
                .map(|l| {
                    l.trim_end_matches(" \\\\")
                        .split(" & ")
                        .map(str::to_string)
                        .collect()
                })
                .collect()
        };
        let num = |s: &str| -> f64 {
            s.split_whitespace()
                .next()
                .unwrap()
                .parse()
                .unwrap_or_else(|_| panic!("{s}"))
        };
        for (u, want) in v["unknowns"].as_object().unwrap() {
            let want = want.as_f64().unwrap();
            for cells in [md_cells(u), tex_cells(u)] {
                assert!(!cells.is_empty(), "{name}: no row for {u}");
                close(&format!("{name}: {u}"), num(&cells[0][1]), want, 1e-9);
            }
        }
        for (q, g) in v["generalized_forces"].as_object().unwrap() {
            for (term, want) in g["terms"].as_object().unwrap() {
                let want = want.as_f64().unwrap();
                let section = md.split("## Virtual work").nth(1).unwrap();
                let section = section.split("\n## ").next().unwrap();
                // the column of Q_q, from the table's header
                let col = section
                    .lines()
                    .find(|l| l.starts_with("| term |"))
                    .unwrap()
                    .trim_matches('|')
                    .split(" | ")
                    .position(|c| c.trim() == format!("Q_{q}"))
                    .unwrap();
                let row: Vec<String> = section
                    .lines()
                    .find(|l| l.starts_with(&format!("| {term} |")))
                    .unwrap_or_else(|| panic!("{name}: no row for {term}"))
                    .trim_matches('|')
                    .split(" | ")
                    .map(|c| c.trim().to_string())
                    .collect();
                let got = num(&row[col]);
                assert!(
                    (got - want).abs()
                        <= 1e-9 * want.abs().max(1e-9 * g["scale"].as_f64().unwrap()),
                    "{name}: {term} in Q_{q}: {got} vs {want}"
                );
            }
        }
        assert!(html.starts_with("<!DOCTYPE html>") && html.contains("<svg"));
        assert!(tex.contains("\\begin{tabular}"));
    }
}

#[test]
fn bad_picture_input_exits_2_with_the_place() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["draw", "problems/tethered_cart.json", "--fbd", "wheel"],
            "--fbd",
        ),
        (
            &[
                "draw",
                "problems/tethered_cart.json",
                "--displacements",
                "zeta",
            ],
            "--displacements",
        ),
        (
            &["draw", "problems/tethered_cart.json", "--set", "zeta=1"],
            "--set",
        ),
        (
            &[
                "solve",
                "problems/rod_pivot.json",
                "--all",
                "--format",
                "md",
            ],
            "--format",
        ),
        (
            &[
                "sweep",
                "problems/tethered_cart.json",
                "--param",
                "zeta=0..1",
            ],
            "--param",
        ),
        (
            &[
                "sweep",
                "problems/tethered_cart.json",
                "--param",
                "theta=1..1",
            ],
            "--param",
        ),
        (
            &[
                "sweep",
                "problems/tethered_cart.json",
                "--param",
                "theta=0.1..1",
                "--steps",
                "0",
            ],
            "--steps",
        ),
        (
            &[
                "sweep",
                "problems/tethered_cart.json",
                "--param",
                "theta=0.1..foo",
            ],
            "--param",
        ),
        (
            &["energy", "problems/rod_pivot.json", "--coordinate", "phi"],
            "--coordinate",
        ),
        (
            &[
                "energy",
                "problems/rod_pivot.json",
                "--coordinate",
                "theta",
                "--range",
                "1..1",
            ],
            "--range",
        ),
    ];
    for (args, place) in cases {
        let (code, _, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(place), "{args:?} does not name {place}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_structures_sweep_carries_its_member_forces() {
    // the roof truss: apex load P = 1000 over span L = 4 at height h; tie AB pulls P L / (4 h),
    // each rafter pushes P / (2 sin α) with tan α = 2h / L
    let (code, out, err) = run(&[
        "sweep",
        "problems/roof_truss.json",
        "--param",
        "h=0.5..3",
        "--steps",
        "5",
        "--csv",
    ]);
    assert_eq!(code, 0, "{err}");
    for r in csv(&out) {
        let h: f64 = r["h"].parse().unwrap();
        let alpha = (2.0 * h / 4.0).atan();
        close(
            "tie AB",
            r["AB"].parse().unwrap(),
            1000.0 * 4.0 / (4.0 * h),
            1e-9,
        );
        close(
            "rafter AC",
            r["AC"].parse().unwrap(),
            -1000.0 / (2.0 * alpha.sin()),
            1e-9,
        );
        assert_eq!(r["stability"], "rigid");
    }
}

#[test]
fn an_inverted_rods_sweep_loses_stability_where_k_is_w_l_over_2() {
    // upright on a torsion spring: V = k θ²/2 + W (l/2) cos θ, stable for k > W l / 2 = 5
    let (code, out, err) = run(&[
        "sweep",
        "tests/fixtures/rod_on_spring.json",
        "--param",
        "k=8..2.5",
        "--steps",
        "10",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let events = v["events"].as_array().unwrap();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0]["kind"], "stability_change");
    assert!((events[0]["at"].as_f64().unwrap() - 5.0).abs() < 1e-7);
    for r in v["rows"].as_array().unwrap() {
        let k = r["value"].as_f64().unwrap();
        assert!(r["unknowns"]["theta"].as_f64().unwrap().abs() < 1e-12);
        let want = if k > 5.0 { "stable" } else { "unstable" };
        assert_eq!(r["stability"], want, "at k = {k}");
    }
}

#[test]
fn a_snap_through_sweep_finds_the_limit_point_and_snaps_to_the_far_branch() {
    // P = k y (L0 / sqrt(a² + y²) − 1), k = 100, a = 1, L0 = 2; the upper branch's largest P
    // is at (a² + y²)^(3/2) = L0 a²
    let (k, a, l0) = (100.0f64, 1.0f64, 2.0f64);
    let load = |y: f64| k * y * (l0 / (a * a + y * y).sqrt() - 1.0);
    let y_star = ((l0 * a * a).powf(2.0 / 3.0) - a * a).sqrt();
    let p_max = load(y_star);
    let (code, out, err) = run(&[
        "sweep",
        "tests/fixtures/snap_through.json",
        "--param",
        "P=0..60",
        "--steps",
        "12",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let events = v["events"].as_array().unwrap();
    assert_eq!(events.len(), 1, "{events:?}");
    assert_eq!(events[0]["kind"], "fold");
    close(
        "the limit load",
        events[0]["at"].as_f64().unwrap(),
        p_max,
        1e-6,
    );
    for r in v["rows"].as_array().unwrap() {
        let p = r["value"].as_f64().unwrap();
        let y = r["unknowns"]["y"].as_f64().unwrap();
        close(&format!("P at y = {y}"), load(y), p, 1e-9 * k);
        assert_eq!(r["stability"], "stable");
        if p < p_max {
            assert_eq!(r["branch"], 0);
            assert!(
                y > y_star,
                "below the limit point the collar stays up: y = {y}"
            );
        } else {
            // snapped through: the far branch, where the spring is stretched
            assert_eq!(r["branch"], 1);
            assert!(y < -(l0 * l0 - a * a).sqrt(), "y = {y} after the snap");
        }
    }
}

/// A text's box and its text.
type Labelled = ([f64; 4], String);

/// The segments of the bars drawn, and the boxes of the texts (as the drawing estimates them:
/// 0.6 em per character, 1.2 em high, the baseline a quarter em above the box's bottom).
fn bars_and_labels(svg: &str) -> (Vec<[f64; 4]>, Vec<Labelled>) {
    let doc = usvg::roxmltree::Document::parse(svg).unwrap();
    let num = |n: &usvg::roxmltree::Node, a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
    let mut bars = Vec::new();
    let mut labels = Vec::new();
    for n in doc.descendants() {
        if n.has_tag_name("line")
            && n.parent()
                .and_then(|p| p.attribute("class"))
                .is_some_and(|c| c == "body bar")
        {
            bars.push([num(&n, "x1"), num(&n, "y1"), num(&n, "x2"), num(&n, "y2")]);
        }
        if n.has_tag_name("text") {
            let text = n.text().unwrap_or_default().to_string();
            let (x, y) = (num(&n, "x"), num(&n, "y"));
            let w = 0.6 * 12.0 * text.chars().count() as f64;
            labels.push(([x, y + 3.0 - 14.4, x + w, y + 3.0], text));
        }
    }
    (bars, labels)
}

/// Whether the segment a–b comes within `clear` of the box.
fn crosses(s: [f64; 4], r: [f64; 4], clear: f64) -> bool {
    let r = [r[0] - clear, r[1] - clear, r[2] + clear, r[3] + clear];
    // sample the segment finely: a label is 14 px high, the samples 0.5 px apart
    let len = (s[2] - s[0]).hypot(s[3] - s[1]);
    let n = (len / 0.5).ceil().max(1.0) as usize;
    (0..=n).any(|i| {
        let t = i as f64 / n as f64;
        let (x, y) = (s[0] + t * (s[2] - s[0]), s[1] + t * (s[3] - s[1]));
        x > r[0] && x < r[2] && y > r[1] && y < r[3]
    })
}

#[test]
fn no_label_lies_on_a_bar() {
    for name in BUNDLED {
        let p = problem(name);
        let s = p.solve().unwrap();
        for opts in [
            DrawOptions {
                reactions: true,
                ..Default::default()
            },
            DrawOptions {
                displacements: s.generalized_forces.keys().next().cloned(),
                ..Default::default()
            },
        ] {
            let svg = p.draw(&s, &opts).unwrap().svg;
            let (bars, labels) = bars_and_labels(&svg);
            for (r, text) in &labels {
                for b in &bars {
                    assert!(
                        !crosses(*b, *r, 3.0),
                        "{name} ({opts:?}): the label \"{text}\" at {r:?} lies on the bar {b:?}"
                    );
                }
            }
        }
    }
}

/// A bar's length: its value in the file at the problem's parameter values.
fn bar_length(p: &virtwork::Problem, v: &virtwork::format::Value) -> f64 {
    use virtwork::format::Value;
    match v {
        Value::Number(x) => *x,
        Value::Expr(s) => {
            let names = p.parameter_names();
            let e =
                virtwork::expr::Expr::parse(s, &|n| names.iter().position(|m| *m == n)).unwrap();
            e.eval(&p.parameter_values().unwrap()).unwrap()
        }
    }
}

#[test]
fn every_bundled_bar_is_drawn_along_its_pose() {
    for name in BUNDLED {
        let p = problem(name);
        let s = p.solve().unwrap();
        let d = p.draw(&s, &DrawOptions::default()).unwrap();
        let pix = render(&d.svg);
        for body in &p.file().bodies {
            let virtwork::format::Body::Bar {
                name: bar, length, ..
            } = body
            else {
                continue;
            };
            let l = bar_length(&p, length);
            let pose = &s.poses[bar];
            // along the middle half (the ends carry joints); an arrow may cover a sample or two
            let grey = [0.25, 0.35, 0.45, 0.55, 0.65, 0.75]
                .iter()
                .filter(|t| {
                    let at = [
                        pose.x + *t * l * pose.angle.cos(),
                        pose.y + *t * l * pose.angle.sin(),
                    ];
                    is_body_grey(rgb(&pix, d.view.to_pixel(at)))
                })
                .count();
            assert!(
                grey >= 4,
                "{name}: {bar} is grey at only {grey} of 6 points along its pose"
            );
        }
    }
}

#[test]
fn the_plots_parse_and_are_drawn() {
    let p = problem("slider_crank.json");
    let path = p
        .sweep("theta", 10f64.to_radians(), 350f64.to_radians(), 34)
        .unwrap();
    let e = problem("rod_pivot.json")
        .energy("theta", None, 120)
        .unwrap();
    for svg in [
        virtwork::plot::sweep_svg(&path).unwrap(),
        virtwork::plot::energy_svg(&e).unwrap(),
    ] {
        usvg::roxmltree::Document::parse(&svg).expect("the plot is XML");
        let pix = render(&svg);
        // the curve is drawn in the palette's blue (31, 111, 178), antialiased against white
        let blue = pix
            .pixels()
            .iter()
            .filter(|c| i32::from(c.blue()) - i32::from(c.red()) > 60)
            .count();
        assert!(blue > 300, "only {blue} pixels of the curve");
    }
}
