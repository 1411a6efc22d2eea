//! The report answers the engineer's questions first (issue 15): the verdict, the badge, the
//! figures and the validation plot at the top; then the workspace map, the trust section, the
//! advice and the appendix; and `tau report --compare` on two calibrations.

use serde_json::Value;
use std::path::Path;
use tau_tests::{tau, temp_dir, thesis_geometry_json, write};

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&read(p)).unwrap()
}

fn at(html: &str, needle: &str) -> usize {
    html.find(needle)
        .unwrap_or_else(|| panic!("{needle:?} not in the page"))
}

fn demo(dir: &Path, out: &str, seed: &str) {
    let r = tau(dir, &["demo", "--out", out, "--seed", seed, "--quiet"]);
    assert_eq!(r.code, 0, "{r:?}");
}

/// How the report prints micrometres (docs/report.md): no decimals from 100 um, one from 10 um,
/// two below.
fn shown_um(v: f64) -> String {
    match v.abs() {
        a if a >= 99.95 => format!("{v:.0}"),
        a if a >= 9.995 => format!("{v:.1}"),
        _ => format!("{v:.2}"),
    }
}

/// A length of `v` micrometres as a sentence of the report writes it: `shown_um` and `µm`
/// below 1 mm, millimetres to three figures from 1 mm.
fn shown_length(v: f64) -> String {
    if v >= 999.5 {
        let mm = v / 1000.0;
        match mm {
            a if a >= 99.95 => format!("{mm:.0} mm"),
            a if a >= 9.995 => format!("{mm:.1} mm"),
            _ => format!("{mm:.2} mm"),
        }
    } else {
        format!("{} µm", shown_um(v))
    }
}

/// The 95 % interval of an RMS on `poses` poses with per-axis RMS `axes`, written apart from
/// tau's: Satterthwaite's degrees of freedom and the Wilson-Hilferty approximation of the
/// chi-square quantiles, `k (1 - 2/(9k) + z sqrt(2/(9k)))^3` (good to about 0.1 % from 100
/// degrees of freedom).
fn rms_interval_wh(rms: f64, axes: [f64; 3], poses: usize) -> (f64, f64) {
    let m = axes.map(|a| a * a);
    let k = poses as f64 * m.iter().sum::<f64>().powi(2) / m.iter().map(|v| v * v).sum::<f64>();
    let q = |z: f64| k * (1.0 - 2.0 / (9.0 * k) + z * (2.0 / (9.0 * k)).sqrt()).powi(3);
    let z = 1.959_964;
    (rms * (k / q(z)).sqrt(), rms * (k / q(-z)).sqrt())
}

/// The per-axis RMS of a validation report's `per_axis_rms_um`.
fn axes(v: &Value) -> [f64; 3] {
    let a = v["per_axis_rms_um"].as_array().unwrap();
    [0, 1, 2].map(|i| a[i].as_f64().unwrap())
}

/// The content of the paragraph or span with `id` (up to its `</p>` or `</span>`).
fn element<'a>(html: &'a str, id: &str) -> &'a str {
    let open = format!("id=\"{id}\">");
    let k = at(html, &open) + open.len();
    let rest = &html[k..];
    let end = [rest.find("</p>"), rest.find("</span>")]
        .into_iter()
        .flatten()
        .min()
        .unwrap();
    &rest[..end]
}

#[test]
fn the_demo_reports_first_screen_holds_verdict_badge_figures_and_plot() {
    let d = temp_dir();
    demo(d.path(), "run", "2026");
    let run = d.path().join("run");
    let html = read(&run.join("report/report.html"));
    let result = json(&run.join("result-full.json"));
    let after = &result["validation_after"];
    let before = &result["validation_before"];
    // The first screen comes before every other section and is short: badge, verdict,
    // figures and the validation plot all before the workspace section, within the first
    // 4 % of the page.
    let workspace = at(&html, "<h2 id=\"workspace\">");
    // The appendix's summary says where the tracker stood (the frame file's translation, to
    // the digits shown).
    let t = result["frame"]["translation_m"][0].as_f64().unwrap();
    let row = format!("machine = R tracker + t: t = ({t:.6},");
    assert!(at(&html, "Summary of the identification") < at(&html, &row));
    for id in [
        "id=\"fitness\"",
        "id=\"badge\"",
        "id=\"verdict\"",
        "id=\"figures\"",
        "id=\"deploy\"",
        "id=\"metadata\"",
        "<figure id=\"validation\">",
        "Badge rule: pass: validated RMS (gross shots left out) within 1.3x the predicted RMS",
    ] {
        let k = at(&html, id);
        assert!(
            k < workspace && k < html.len() / 25,
            "{id} at {k} of {}",
            html.len()
        );
    }
    // The figures are the result file's, rounded as shown.
    let rms = after["rms_um"].as_f64().unwrap();
    let max = after["max_um"].as_f64().unwrap();
    let poses = after["poses"].as_u64().unwrap();
    let sentence = &html[at(&html, "id=\"verdict\">")..];
    let sentence = &sentence[..sentence.find("</p>").unwrap()];
    assert!(
        sentence.contains(&format!(
            "{} RMS ({} max) on {poses} validation poses",
            shown_length(rms),
            shown_length(max)
        )),
        "{sentence}"
    );
    assert!(sentence.contains(&format!(
        "down from {} RMS",
        shown_length(before["rms_um"].as_f64().unwrap())
    )));
    let floor = result["accuracy"]["noise_floor_um"].as_f64().unwrap();
    assert!(sentence.contains(&format!("noise alone gives {}", shown_length(floor))));
    // Good enough: the default tolerance, named as one, held against the interval of the RMS
    // (derived here apart from tau's code).
    let (lo, hi) = rms_interval_wh(rms, axes(after), poses as usize);
    let answer = element(&html, "fitness");
    let want = if hi <= 50.0 {
        "Meets 50 µm RMS"
    } else if lo > 50.0 {
        "Does not meet 50 µm RMS"
    } else {
        "Cannot tell whether it meets 50 µm RMS"
    };
    assert_eq!(answer, want);
    let figures = element(&html, "headline");
    assert!(
        figures.contains(&format!(
            "(95 % interval {} to {} µm) on {poses} poses",
            shown_um(lo),
            shown_um(hi)
        )),
        "{figures} vs {lo} {hi}"
    );
    assert!(figures.contains("the tolerance is the default: set it with --tolerance-um"));
    // What to deploy and what made it, and where the page comes from.
    let deploy = element(&html, "deploy");
    assert!(deploy.contains("calibrated-full.json") && deploy.contains("table-full.csv"));
    assert!(html.contains("made by <code>tau demo --seed 2026 --out run</code>"));
    let meta = element(&html, "metadata");
    for key in [
        "report drawn: 20",
        "tau: ",
        "noise: tracker 10.0 µm per axis",
    ] {
        assert!(meta.contains(key), "{key}: {meta}");
    }
    assert!(
        !html.contains(" um ") && !html.contains("(um)"),
        "micrometres as µm"
    );
    // The libraries' messages quote names between backticks: shown as code, never as text
    // (the demo's `frame.z` warning).
    assert!(
        html.contains("<code>frame.z</code>"),
        "the warning's code span"
    );
    assert!(!html.contains('`'), "a backtick shown as text");
    // The floor of 10 um per axis tracker noise and 1 um encoder noise: about sqrt(3) 10.
    assert!((floor - 17.3).abs() < 1.0, "{floor}");
    // The badge follows the rule from the file's numbers.
    let predicted = result["accuracy"]["predicted_validation"]["predicted_rms_um"]
        .as_f64()
        .unwrap();
    let ratio = rms / predicted;
    // Shots in the calibration's own tracker set-up are predicted from the joint machine +
    // frame covariance: the prediction is of the measured size (it was 0.01x with the
    // machine parameters' marginal block, which carries the motions the frame takes up).
    assert!((0.7..1.4).contains(&ratio), "ratio {ratio}");
    let badge = if ratio > 2.0 {
        "fail"
    } else if ratio <= 1.3 && after.get("outliers").is_none() {
        "pass"
    } else {
        "attention"
    };
    assert!(
        html.contains(&format!("<span class=\"badge {badge}\" id=\"badge\">")),
        "ratio {ratio}"
    );
    assert!(html.contains(&format!(
        "is {ratio:.2}x the predicted {} µm",
        shown_um(predicted)
    )));
    // The plot: one dot per validation pose before and after.
    let plot = &html[at(&html, "<figure id=\"validation\">")..];
    let plot = &plot[..plot.find("</figure>").unwrap()];
    assert_eq!(plot.matches("class=\"before\"").count(), poses as usize);
    assert_eq!(plot.matches("class=\"after\"").count(), poses as usize);
    // The sections, in order, the appendix collapsed below the rest.
    let order: Vec<usize> = [
        "<h2 id=\"workspace\">",
        "<figure id=\"workspace-map\">",
        "<h2 id=\"trust\">",
        "Measured against predicted",
        "<h2 id=\"next\">",
        "<details id=\"appendix\">",
        ">Parameters (full)</h3>",
        ">Fixed parameters</h3>",
        "<figure id=\"correlation\">",
        "<figure id=\"singular-values\">",
        "<figure id=\"convergence\">",
        ">Inputs</h3>",
    ]
    .iter()
    .map(|s| at(&html, s))
    .collect();
    assert!(order.windows(2).all(|w| w[0] < w[1]), "{order:?}");
    assert!(!html.contains("<details open"));
    // Fixed parameters in plain words, at most three names each; the full text stays in the
    // JSON.
    assert!(!html.contains("linear combination"));
    let fixed = result["fixed"].as_array().unwrap();
    assert!(fixed.len() > 10);
    for f in fixed {
        let name = f["name"].as_str().unwrap();
        let row = &html[at(
            &html,
            &format!("<td class=\"name\">{name}</td><td class=\"name\">"),
        )..];
        let reason = &row[row.find("</td><td class=\"name\">").unwrap() + 22..];
        let reason = &reason[..reason.find("</td>").unwrap()];
        // The frame convention's reason is plain words already.
        if reason.starts_with("defines the machine frame") {
            continue;
        }
        assert!(reason.starts_with("cannot be told apart from "), "{reason}");
        let names = reason["cannot be told apart from ".len()..]
            .split(" and ")
            .next()
            .unwrap();
        assert!(names.split(", ").count() <= 3, "{reason}");
    }
    // The workspace map: three slices, every calibration and validation pose drawn once.
    let map = read(&run.join("report/workspace.svg"));
    assert_eq!(map.matches("class=\"slice\"").count(), 3);
    let cal = result["measurements"].as_u64().unwrap() as usize;
    assert_eq!(map.matches("class=\"calibration\"").count(), cal);
    assert_eq!(map.matches("class=\"validation\"").count(), poses as usize);
    let ws = &result["accuracy"]["workspace"];
    let cells = ws["x_m"].as_array().unwrap().len() * ws["y_m"].as_array().unwrap().len() * 3;
    assert_eq!(map.matches("class=\"cell\"").count(), cells);
    // The legend spans the map's values.
    let values: Vec<f64> = ws["std_um"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|s| s.as_array().unwrap().iter())
        .flat_map(|r| r.as_array().unwrap().iter())
        .filter_map(|v| v.as_f64())
        .collect();
    let hi = values.iter().copied().fold(0.0, f64::max);
    assert!(map.contains(&format!(">{hi:.1}</text>")), "legend top {hi}");
    assert!((hi - ws["max_um"].as_f64().unwrap()).abs() < 1e-9);
    // Inputs with their checksums: the SHA-256 of the files on disk.
    for file in ["measurements.csv", "validation.csv"] {
        let row = format!("<tr><th>{file} sha256</th><td>");
        let k = at(&html, &row) + row.len();
        let digest = &html[k..k + 64];
        assert!(digest.chars().all(|c| c.is_ascii_hexdigit()), "{digest}");
    }
    // No script and nothing loaded from elsewhere; a viewport for phones.
    assert!(!html.contains("<script") && !html.contains(" src=") && !html.contains("<link"));
    assert!(html.contains("name=\"viewport\""));
}

#[test]
fn calibrate_report_of_a_simpler_model_advises_full_and_report_redraws_it() {
    let d = temp_dir();
    demo(d.path(), "run", "2026");
    let run = d.path().join("run");
    let args = [
        "calibrate",
        "--measurements",
        "measurements.csv",
        "--validation",
        "validation.csv",
        "--error-model",
        "link6",
        "--tracker-sigma-um",
        "10",
        "--encoder-sigma-um",
        "1",
        "--output",
        "r6.json",
        "--report",
        "rep6",
    ];
    let r = tau(&run, &args);
    assert_eq!(r.code, 0, "{r:?}");
    let html = read(&run.join("rep6/report.html"));
    for id in [
        "id=\"badge\"",
        "id=\"verdict\"",
        "<figure id=\"validation\">",
        "<figure id=\"workspace-map\">",
        "<h2 id=\"trust\">",
        "<h2 id=\"next\">",
        "<details id=\"appendix\">",
    ] {
        at(&html, id);
    }
    // link6 leaves hundreds of micrometres against a floor of about 17: use-full, and a fail
    // badge (the validation is far above the prediction).
    let result = json(&run.join("r6.json"));
    let rms = result["validation_after"]["rms_um"].as_f64().unwrap();
    let floor = result["accuracy"]["noise_floor_um"].as_f64().unwrap();
    assert!(rms > 3.0 * floor, "{rms} {floor}");
    assert!(html.contains("[use-full]"));
    assert!(html.contains(&format!(
        "The model link6 leaves {} µm RMS on validation",
        shown_um(rms)
    )));
    // The badge follows the rule from the file's numbers. (With the tracker's frame
    // estimated the prediction uses the machine parameters' marginal covariance, which
    // carries the frame-correlated near-rigid uncertainty: it is pessimistic, so link6's
    // badge is no longer a certain `fail`; docs/report.md.)
    let predicted = result["accuracy"]["predicted_validation"]["predicted_rms_um"]
        .as_f64()
        .unwrap();
    let ratio = rms / predicted;
    let badge = if ratio > 2.0 {
        "fail"
    } else if ratio <= 1.3 && result["validation_after"].get("outliers").is_none() {
        "pass"
    } else {
        "attention"
    };
    assert!(
        html.contains(&format!("<span class=\"badge {badge}\"")),
        "ratio {ratio}"
    );
    // The checksums of the files read.
    assert!(html.contains("<tr><th>measurements sha256</th>"));
    assert!(html.contains("<tr><th>validation sha256</th>"));
    // tau report draws the same page from the file.
    let r = tau(&run, &["report", "r6.json", "--out", "again"]);
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(html, read(&run.join("again/report.html")));
}

/// One bad shot never fails a good machine (issue 31): a validation pose 3 mm off is left out
/// of the verdict's figures, named beside it, listed in the trust section and in the advice;
/// the verdict is the one of the other 39 poses, and the reason line says what the trust
/// section lists.
#[test]
fn a_gross_validation_shot_is_left_out_of_the_verdict_and_named() {
    let d = temp_dir();
    demo(d.path(), "run", "2026");
    let run = d.path().join("run");
    // Move validation pose 5 (line 6) by 3 mm in x.
    let text = read(&run.join("validation.csv"));
    write(&run, "bad-validation.csv", &with_gross_shots(&text, &[5]));
    let r = tau(
        &run,
        &[
            "calibrate",
            "--measurements",
            "measurements.csv",
            "--validation",
            "bad-validation.csv",
            "--error-model",
            "full",
            "--tracker-sigma-um",
            "10",
            "--encoder-sigma-um",
            "1",
            "--tolerance-um",
            "25",
            "--output",
            "r.json",
            "--output-geometry",
            "g.json",
            "--report",
            "rep",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let html = read(&run.join("rep/report.html"));
    let result = json(&run.join("r.json"));
    // The file to deploy and the command that wrote it, on the first screen.
    let deploy = element(&html, "deploy");
    assert!(
        deploy.contains("<code>g.json</code> (the calibrated geometry"),
        "{deploy}"
    );
    assert!(
        deploy.contains("made by <code>tau calibrate --measurements measurements.csv"),
        "{deploy}"
    );
    assert!(run.join("g.json").exists());
    let after = &result["validation_after"];
    let clean = &after["without_outliers"];
    assert_eq!(clean["poses"], 39);
    // The verdict is the clean poses' one, with its interval derived here.
    let rms = clean["rms_um"].as_f64().unwrap();
    let (lo, hi) = rms_interval_wh(rms, axes(clean), 39);
    let want = if hi <= 25.0 {
        "Meets 25 µm RMS"
    } else if lo > 25.0 {
        "Does not meet 25 µm RMS"
    } else {
        "Cannot tell whether it meets 25 µm RMS"
    };
    assert_eq!(element(&html, "fitness"), want);
    // A good machine: with the shot its RMS is far above the tolerance, without it within.
    assert!(
        after["rms_um"].as_f64().unwrap() > 100.0 && hi < 25.0,
        "{rms} {hi}"
    );
    let figures = element(&html, "headline");
    assert!(
        figures.contains(&format!("validated {} µm RMS", shown_um(rms)))
            && figures.contains("on 39 poses, 1 gross shot left out"),
        "{figures}"
    );
    let detail = element(&html, "fitness-detail");
    assert!(
        detail.contains("bad-validation.csv:6: measurement 5"),
        "{detail}"
    );
    // The trust badge follows the clean ratio, and says what the trust section lists.
    let predicted = result["accuracy"]["predicted_validation"]["predicted_rms_um"]
        .as_f64()
        .unwrap();
    let ratio = rms / predicted;
    assert!(ratio <= 1.3, "{ratio}");
    assert!(
        html.contains("<span class=\"badge pass\""),
        "{}",
        element(&html, "reason")
    );
    let reason = element(&html, "reason");
    assert!(
        reason.contains(&format!("is {ratio:.2}x the predicted")),
        "{reason}"
    );
    assert!(
        reason.contains("1 gross validation shot(s) left out"),
        "{reason}"
    );
    let trust = &html[at(&html, "<h2 id=\"trust\">")..at(&html, "<h2 id=\"next\">")];
    assert!(trust.contains("1 validation pose(s) flagged"), "{trust}");
    assert!(
        trust.contains("bad-validation.csv:6: measurement 5"),
        "{trust}"
    );
    let next = &html[at(&html, "<h2 id=\"next\">")..at(&html, "<details")];
    assert!(next.contains("[remeasure-outliers]") && next.contains("bad-validation.csv:6"));
    // The noise was given: noise-unknown is silent, and a model that explains the data draws
    // no misfit advice from one bad shot.
    assert!(
        !next.contains("[noise-unknown]") && !next.contains("[model-misfit]"),
        "{next}"
    );
    assert!(html.contains("calibrated, 1 gross shot(s) left out"));
    // Without a given noise the identification estimates it; the report says so and asks
    // for it.
    let r = tau(
        &run,
        &[
            "calibrate",
            "--measurements",
            "measurements.csv",
            "--validation",
            "bad-validation.csv",
            "--error-model",
            "full",
            "--report",
            "rep2",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let html = read(&run.join("rep2/report.html"));
    assert!(html.contains("[noise-unknown]"));
    assert!(html.contains("(estimated by the identification; no noise was given)"));
}

/// Neither the 10-pose `full` calibration (3 spare residuals) nor three gross shots fitted
/// with the outlier test off is PASS (issue 31), however the validation compares with the
/// prediction.
#[test]
fn too_few_spare_residuals_or_gross_shots_with_the_test_off_never_pass() {
    let d = temp_dir();
    demo(d.path(), "run", "2026");
    let run = d.path().join("run");
    let text = read(&run.join("measurements.csv"));
    let ten: Vec<&str> = text.lines().take(11).collect();
    write(&run, "m10.csv", &(ten.join("\n") + "\n"));
    write(&run, "m3.csv", &with_gross_shots(&text, &[5, 17, 33]));
    for (m, extra, why) in [
        ("m10.csv", &[][..], "only 3 spare residuals"),
        (
            "m3.csv",
            &["--outliers", "off"][..],
            "the outlier test was off and 3 calibration",
        ),
        (
            "m3.csv",
            &[
                "--outliers",
                "off",
                "--tracker-sigma-um",
                "10",
                "--encoder-sigma-um",
                "1",
            ][..],
            "x the stated noise",
        ),
    ] {
        let mut args = vec![
            "calibrate",
            "--measurements",
            m,
            "--validation",
            "validation.csv",
            "--error-model",
            "full",
            "--output",
            "r.json",
            "--report",
            "rep",
            "--force",
        ];
        args.extend(extra);
        let r = tau(&run, &args);
        assert_eq!(r.code, 0, "{r:?}");
        let html = read(&run.join("rep/report.html"));
        assert!(
            !html.contains("<span class=\"badge pass\""),
            "{m} {extra:?}"
        );
        assert!(
            element(&html, "reason").contains(why),
            "{}",
            element(&html, "reason")
        );
        let result = json(&run.join("r.json"));
        if m == "m10.csv" {
            assert_eq!(result["degrees_of_freedom"], 3);
        }
    }
}

/// `--tolerance-um` on the demo (issue 31): 25 um meets, 15 does not, 19 lies inside the
/// interval; each answer as the interval derived here says, the interval shown.
#[test]
fn the_demo_answers_each_tolerance_from_the_interval_of_its_rms() {
    let d = temp_dir();
    for (t, want) in [
        ("25", "Meets 25 µm RMS"),
        ("15", "Does not meet 15 µm RMS"),
        ("19", "Cannot tell whether it meets 19 µm RMS"),
    ] {
        let out = format!("run{t}");
        let r = tau(
            d.path(),
            &["demo", "--out", &out, "--tolerance-um", t, "--quiet"],
        );
        assert_eq!(r.code, 0, "{r:?}");
        let run = d.path().join(&out);
        let result = json(&run.join("result-full.json"));
        assert_eq!(result["tolerance_um"].as_f64().unwrap().to_string(), t);
        let after = &result["validation_after"];
        let rms = after["rms_um"].as_f64().unwrap();
        let poses = after["poses"].as_u64().unwrap() as usize;
        let (lo, hi) = rms_interval_wh(rms, axes(after), poses);
        let tol: f64 = t.parse().unwrap();
        let derived = if hi <= tol {
            "Meets"
        } else if lo > tol {
            "Does not meet"
        } else {
            "Cannot tell"
        };
        assert!(want.starts_with(derived), "{t}: {lo} {hi}");
        let html = read(&run.join("report/report.html"));
        assert_eq!(element(&html, "fitness"), want);
        let shown = format!("(95 % interval {} to {} µm)", shown_um(lo), shown_um(hi));
        assert!(element(&html, "headline").contains(&shown), "{shown}");
        assert!(
            r.stdout
                .contains(&format!("is it good enough (full): {want}")),
            "{}",
            r.stdout
        );
        // `tau report` takes the result's tolerance, or its own.
        let r = tau(&run, &["report", "result-full.json", "--out", "again"]);
        assert_eq!(r.code, 0, "{r:?}");
        assert_eq!(
            element(&read(&run.join("again/report.html")), "fitness"),
            want
        );
    }
    let run = d.path().join("run25");
    let r = tau(
        &run,
        &[
            "report",
            "result-full.json",
            "--out",
            "t15",
            "--tolerance-um",
            "15",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert_eq!(
        element(&read(&run.join("t15/report.html")), "fitness"),
        "Does not meet 15 µm RMS"
    );
    // Given to calibrate with nowhere to go, it is refused, not ignored.
    let r = tau(
        &run,
        &[
            "calibrate",
            "--measurements",
            "measurements.csv",
            "--tolerance-um",
            "25",
        ],
    );
    assert_eq!(r.code, 2, "{r:?}");
    assert!(
        r.stderr.contains("--tolerance-um") && r.stderr.contains("--report"),
        "{}",
        r.stderr
    );
    for bad in ["0", "-3", "nan", "2e6"] {
        let flag = format!("--tolerance-um={bad}");
        let r = tau(&run, &["report", "result-full.json", "--out", "bad", &flag]);
        assert_eq!(r.code, 2, "{bad}: {r:?}");
        assert!(r.stderr.contains("--tolerance-um"), "{}", r.stderr);
        assert!(!run.join("bad").exists());
    }
}

/// Compare done right (issue 31): the demo's link6 and full results, each on the other's
/// validation set in its own tracker frame, at its own validation accuracy (the set is the
/// same: within 1 %); every link length matched by name; two halves of one session flag
/// nothing at 3 standard deviations, frames included.
#[test]
fn compare_validates_in_the_right_frame_and_matches_names() {
    let d = temp_dir();
    demo(d.path(), "run", "2026");
    let run = d.path().join("run");
    let r = tau(
        &run,
        &[
            "report",
            "--compare",
            "result-link6.json",
            "result-full.json",
            "--out",
            "cmp",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let html = read(&run.join("cmp/compare.html"));
    for (model, other) in [("link6", "full"), ("full", "link6")] {
        let own = json(&run.join(format!("result-{model}.json")))["validation_after"]["rms_um"]
            .as_f64()
            .unwrap();
        let label = format!(
            "<td class=\"name\">result-{model}.json on result-{other}.json's validation set</td><td>"
        );
        let k = at(&html, &label) + label.len();
        let shown: f64 = html[k..k + html[k..].find('<').unwrap()].parse().unwrap();
        assert!(
            (shown / own - 1.0).abs() < 0.01,
            "{model}: {shown} vs its own {own}"
        );
    }
    for j in 1..=6 {
        assert!(
            html.contains(&format!(
                "<td class=\"name\">link{j}.length</td><td class=\"name\">m</td>"
            )),
            "link{j}.length not matched"
        );
    }
    assert!(
        !html.contains("<td class=\"name\">frame."),
        "frame parameters compared as such"
    );
    assert!(html.contains("id=\"frame-change\"") && html.contains("<figure id=\"significance\">"));
    assert!(html.contains("Warning: different error models (link6 and full)"));

    // Two halves of one session, calibrated apart with the stated noise.
    let m = read(&run.join("measurements.csv"));
    let v = read(&run.join("validation.csv"));
    let (m, v): (Vec<&str>, Vec<&str>) = (m.lines().collect(), v.lines().collect());
    for (h, mr, vr) in [("a", 1..31, 1..21), ("b", 31..61, 21..41)] {
        let half = |lines: &[&str], r: std::ops::Range<usize>| {
            std::iter::once(lines[0])
                .chain(lines[r].iter().copied())
                .collect::<Vec<_>>()
                .join("\n")
                + "\n"
        };
        write(&run, &format!("m_{h}.csv"), &half(&m, mr));
        write(&run, &format!("v_{h}.csv"), &half(&v, vr));
        let (mf, vf, out) = (
            format!("m_{h}.csv"),
            format!("v_{h}.csv"),
            format!("half_{h}.json"),
        );
        let r = tau(
            &run,
            &[
                "calibrate",
                "--measurements",
                &mf,
                "--validation",
                &vf,
                "--error-model",
                "full",
                "--tracker-sigma-um",
                "10",
                "--encoder-sigma-um",
                "1",
                "--output",
                &out,
                "--quiet",
            ],
        );
        assert_eq!(r.code, 0, "{r:?}");
    }
    let r = tau(
        &run,
        &[
            "report",
            "--compare",
            "half_a.json",
            "half_b.json",
            "--out",
            "halves",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    assert!(
        r.stdout
            .contains("no parameter changed by more than 3 standard deviations"),
        "{}",
        r.stdout
    );
    let html = read(&run.join("halves/compare.html"));
    assert_eq!(html.matches("<tr class=\"significant\">").count(), 0);
    assert!(element(&html, "verdict").contains("(within their uncertainty)"));
    // The frames' difference: its significance below 3 in both rows.
    let frames = &html[at(&html, "id=\"frame-change\"")..];
    let frames = &frames[..frames.find("</table>").unwrap()];
    for row in frames.split("<tr>").skip(2) {
        let cells: Vec<&str> = row
            .split("<td>")
            .skip(1)
            .map(|c| c.split('<').next().unwrap())
            .collect();
        let significance: f64 = cells[2].parse().unwrap();
        assert!(significance < 3.0, "{row}");
    }
}

#[test]
fn compare_names_the_parameters_changed_by_more_than_three_sigma() {
    let d = temp_dir();
    demo(d.path(), "a", "2026");
    demo(d.path(), "b", "7");
    let r = tau(
        d.path(),
        &[
            "report",
            "--compare",
            "a/result-full.json",
            "b/result-full.json",
            "--out",
            "cmp",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    // The significant set computed here from the two files.
    let (a, b) = (
        json(&d.path().join("a/result-full.json")),
        json(&d.path().join("b/result-full.json")),
    );
    let estimated = |v: &Value| -> Vec<(String, f64, f64)> {
        v["parameters"]
            .as_array()
            .unwrap()
            .iter()
            // The frame's parameters are corrections of each run's own registration: the
            // frames are compared as rigid motions instead.
            .filter(|p| !p["fixed"].as_bool().unwrap() && p["std"].is_f64())
            .filter(|p| !p["name"].as_str().unwrap().starts_with("frame."))
            .map(|p| {
                (
                    p["name"].as_str().unwrap().to_string(),
                    p["estimate"].as_f64().unwrap(),
                    p["std"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    let eb = estimated(&b);
    let mut want: Vec<String> = estimated(&a)
        .into_iter()
        .filter_map(|(n, va, sa)| {
            let (_, vb, sb) = eb.iter().find(|p| p.0 == n)?;
            ((vb - va).abs() / (sa * sa + sb * sb).sqrt() > 3.0).then_some(n)
        })
        .collect();
    assert!(!want.is_empty(), "two seeds are two machines");
    let line = r
        .stdout
        .lines()
        .find(|l| l.starts_with("changed by more than 3 standard deviations: "))
        .unwrap();
    let mut got: Vec<String> = line["changed by more than 3 standard deviations: ".len()..]
        .split(", ")
        .map(str::to_string)
        .collect();
    want.sort();
    got.sort();
    assert_eq!(got, want);
    let html = read(&d.path().join("cmp/compare.html"));
    assert_eq!(
        html.matches("<tr class=\"significant\">").count(),
        want.len()
    );
    // Each calibration on the other's validation set: two different machines are far apart.
    assert_eq!(html.matches("validation set</td><td>").count(), 2, "{html}");
    assert!(!html.contains("not computed"));

    // A result without its accuracy section (an older file) is compared, and the page says
    // what it lacks.
    let mut old = a.clone();
    old.as_object_mut().unwrap().remove("accuracy");
    write(d.path(), "old.json", &old.to_string());
    let r = tau(
        d.path(),
        &[
            "report",
            "--compare",
            "old.json",
            "b/result-full.json",
            "--out",
            "cmp2",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let html = read(&d.path().join("cmp2/compare.html"));
    assert!(html.contains("not computed: old.json carries no calibrated geometry"));
    assert!(html.contains("not computed: old.json carries no validation measurements"));
}

/// The names `link6` gave the link lengths before they took the raw geometry's, by link.
const OLD_LINK_NAMES: [&str; 6] = ["L1", "L2_1", "L2_2", "L3_1", "L3_2", "L3_3"];

/// `text` (a result or geometry file of `link6`) with the link lengths under their names from
/// before the renaming: the file as an older tau wrote it (the names are all that changed).
fn with_old_names(text: &str) -> String {
    let mut old = text.to_string();
    for (j, name) in OLD_LINK_NAMES.iter().enumerate() {
        old = old.replace(&format!("link{}.length", j + 1), name);
    }
    old
}

/// The page's parameter-change rows: (name, a, b).
fn change_rows(html: &str) -> Vec<(String, String, String)> {
    let table = &html[at(html, "<table class=\"changes\">")..];
    let table = &table[..table.find("</table>").unwrap()];
    table
        .lines()
        .filter(|l| l.starts_with("<tr") && l.contains("<td"))
        .map(|l| {
            let cells: Vec<&str> = l
                .split("<td")
                .skip(1)
                .map(|c| {
                    let c = &c[c.find('>').unwrap() + 1..];
                    &c[..c.find("</td>").unwrap()]
                })
                .collect();
            (cells[0].into(), cells[2].into(), cells[3].into())
        })
        .collect()
}

#[test]
fn a_result_written_before_the_renaming_reports_and_compares_under_the_current_names() {
    let d = temp_dir();
    demo(d.path(), "a", "2026");
    let new = json(&d.path().join("a/result-link6.json"));
    assert_eq!(new["error_model"], "link6");
    let names: Vec<&str> = new["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names[..6],
        [
            "link1.length",
            "link2.length",
            "link3.length",
            "link4.length",
            "link5.length",
            "link6.length"
        ]
    );
    let text = with_old_names(&read(&d.path().join("a/result-link6.json")));
    assert!(text.contains("\"L2_1\"") && !text.contains("link2.length"));
    write(d.path(), "old.json", &text);

    // The old file compares with the new one name by name: every parameter in one row, equal.
    let r = tau(
        d.path(),
        &[
            "report",
            "--compare",
            "old.json",
            "a/result-link6.json",
            "--out",
            "cmp",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let html = read(&d.path().join("cmp/compare.html"));
    assert!(
        !html.contains("Estimated in one calibration only"),
        "{html}"
    );
    let rows = change_rows(&html);
    let estimated = new["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| !p["fixed"].as_bool().unwrap() && p["std"].is_f64())
        // The frame is compared as a rigid motion, not by its parameters.
        .filter(|p| !p["name"].as_str().unwrap().starts_with("frame."))
        .count();
    assert_eq!(rows.len(), estimated);
    for j in 1..=6 {
        let name = format!("link{j}.length");
        let row = rows.iter().find(|r| r.0 == name);
        let row = row.unwrap_or_else(|| panic!("{name} not compared: {rows:?}"));
        assert_eq!(row.1, row.2, "{row:?}");
    }
    assert!(!html.contains("L2_1"), "{html}");

    // Its report is the new file's, byte for byte (page and figures).
    for (file, out) in [("old.json", "rep-old"), ("a/result-link6.json", "rep-new")] {
        let r = tau(d.path(), &["report", file, "--out", out]);
        assert_eq!(r.code, 0, "{r:?}");
    }
    let page = read(&d.path().join("rep-old/report.html"));
    assert!(page.contains("link2.length") && !page.contains("L2_1"));
    let mut pages = std::fs::read_dir(d.path().join("rep-new"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect::<Vec<_>>();
    pages.sort();
    assert!(pages.len() > 1, "{pages:?}");
    for f in &pages {
        let (old, new) = (
            d.path().join("rep-old").join(f),
            d.path().join("rep-new").join(f),
        );
        assert!(
            std::fs::read(&old).unwrap() == std::fs::read(&new).unwrap(),
            "{f:?} differs"
        );
    }

    // A calibrated geometry whose covariance names the lengths the old way predicts as the
    // new one.
    let text = with_old_names(&read(&d.path().join("a/calibrated-link6.json")));
    assert!(text.contains("\"L3_3\""), "{text}");
    write(d.path(), "old-geometry.json", &text);
    let validate = |geometry: &str| {
        let r = tau(
            d.path(),
            &[
                "validate",
                "--geometry",
                geometry,
                "--measurements",
                "a/validation.csv",
                "--frame",
                "a/frame-link6.json",
                "--format",
                "json",
            ],
        );
        assert_eq!(r.code, 0, "{r:?}");
        r.stdout
    };
    let predicted = validate("a/calibrated-link6.json");
    assert!(predicted.contains("predicted_rms_um"), "{predicted}");
    assert_eq!(validate("old-geometry.json"), predicted);

    // link6 and full now name the lengths alike: a length both estimate is compared, and no
    // length is listed as estimated by one calibration only unless the other holds it fixed.
    let full = json(&d.path().join("a/result-full.json"));
    let r = tau(
        d.path(),
        &[
            "report",
            "--compare",
            "old.json",
            "a/result-full.json",
            "--out",
            "cmp-full",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let html = read(&d.path().join("cmp-full/compare.html"));
    let rows = change_rows(&html);
    for j in 1..=6 {
        let name = format!("link{j}.length");
        let free_in_full = full["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["name"] == name.as_str() && !p["fixed"].as_bool().unwrap());
        let compared = rows.iter().any(|r| r.0 == name);
        assert_eq!(compared, free_in_full, "{name}: {rows:?}");
        let only = format!("<li>{name} (only old.json)</li>");
        assert_eq!(html.contains(&only), !free_in_full, "{name}");
    }
    assert!(!html.contains("L2_1"), "{html}");
}

#[test]
fn compare_refuses_bad_input_with_exit_2() {
    let d = temp_dir();
    write(d.path(), "bad.json", "{\"tau_version\": 1");
    for args in [
        vec!["report", "--compare", "bad.json", "--out", "x"],
        vec!["report", "--compare", "bad.json", "bad.json", "--out", "x"],
        vec![
            "report",
            "r.json",
            "--compare",
            "bad.json",
            "bad.json",
            "--out",
            "x",
        ],
        vec!["report", "--out", "x"],
    ] {
        let r = tau(d.path(), &args);
        assert_eq!(r.code, 2, "{args:?}: {r:?}");
        assert!(r.stderr.starts_with("error"), "{r:?}");
    }
    let r = tau(
        d.path(),
        &["report", "--compare", "bad.json", "bad.json", "--out", "x"],
    );
    assert!(
        r.stderr.contains("bad.json:1: not a calibration result"),
        "{}",
        r.stderr
    );
    assert!(!d.path().join("x").exists());
}

/// `text` (a measurements CSV, header first) with the TCP x of the measurements at `rows`
/// (1-based) moved by 3 mm.
fn with_gross_shots(text: &str, rows: &[usize]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for &k in rows {
        let mut cols: Vec<String> = lines[k].split(',').map(str::to_string).collect();
        cols[0] = (cols[0].parse::<f64>().unwrap() + 3e-3).to_string();
        lines[k] = cols.join(",");
    }
    lines.join("\n") + "\n"
}

/// Every result `tau calibrate` writes reads back: each error model with each way of giving
/// the noise (none, tracker, tracker and encoder, encoder alone, the data-sheet error) and
/// each outlier action, on measurements with three gross shots (whose test values overflow:
/// they were written as `null`, which did not read back), and one gross validation shot.
/// `tau report` on the file draws the page `--report` drew from the run itself, byte for
/// byte, so nothing was lost on the way through the file.
#[test]
fn every_result_tau_writes_reads_back_and_redraws_the_same_page() {
    let d = temp_dir();
    demo(d.path(), "run", "2026");
    let run = d.path().join("run");
    write(
        &run,
        "m.csv",
        &with_gross_shots(&read(&run.join("measurements.csv")), &[5, 17, 33]),
    );
    write(
        &run,
        "v.csv",
        &with_gross_shots(&read(&run.join("validation.csv")), &[12]),
    );
    write(&run, "thesis.json", &thesis_geometry_json());
    for (poses, seed, out) in [("60", "3", "tm.csv"), ("40", "8", "tv.csv")] {
        let r = tau(
            &run,
            &[
                "path",
                "random",
                "--geometry",
                "thesis.json",
                "--count",
                poses,
                "--seed",
                seed,
                "--output",
                "tp.csv",
            ],
        );
        assert_eq!(r.code, 0, "{r:?}");
        let r = tau(
            &run,
            &[
                "simulate",
                "--geometry",
                "thesis.json",
                "--poses",
                "tp.csv",
                "--seed",
                seed,
                "--output",
                out,
            ],
        );
        assert_eq!(r.code, 0, "{r:?}");
    }
    let tm = with_gross_shots(&read(&run.join("tm.csv")), &[5, 17, 33]);
    write(&run, "tm.csv", &tm);
    let tv = with_gross_shots(&read(&run.join("tv.csv")), &[12]);
    write(&run, "tv.csv", &tv);
    let noises: [&[&str]; 5] = [
        &[],
        &["--tracker-sigma-um", "10"],
        &["--tracker-sigma-um", "10", "--encoder-sigma-um", "1"],
        &["--tracker-sigma-um", "0", "--encoder-sigma-um", "1"],
        &["--tracker-mpe", "15um+6um/m"],
    ];
    let mut infinite_tests = 0;
    let mut cases = 0;
    for model in ["thesis3", "arm3", "link6", "link6-enc", "full"] {
        for noise in noises {
            for outliers in ["remove", "flag", "off"] {
                let (m, v) = if model == "thesis3" {
                    ("tm.csv", "tv.csv")
                } else {
                    ("m.csv", "v.csv")
                };
                let mut args = vec![
                    "calibrate",
                    "--measurements",
                    m,
                    "--validation",
                    v,
                    "--error-model",
                    model,
                    "--outliers",
                    outliers,
                    "--output",
                    "r.json",
                    "--report",
                    "first",
                    "--force",
                    "--quiet",
                ];
                if model == "thesis3" {
                    args.extend(["--geometry", "thesis.json"]);
                }
                args.extend(noise);
                let r = tau(&run, &args);
                let case = format!("{model} {noise:?} --outliers {outliers}");
                if r.code != 0 {
                    // The data-sheet error needs the tracker's frame; a refusal is a clear
                    // one, not a result that cannot be read.
                    assert_eq!(r.code, 2, "{case}: {r:?}");
                    assert!(r.stderr.contains("--tracker-mpe"), "{case}: {}", r.stderr);
                    continue;
                }
                cases += 1;
                let text = read(&run.join("r.json"));
                let doc: Value = serde_json::from_str(&text).unwrap();
                for o in doc["outliers"].as_array().unwrap() {
                    let t = &o["test"];
                    assert!(t.is_f64() || t == "inf", "{case}: test {t}");
                    infinite_tests += usize::from(t == "inf");
                }
                let r = tau(&run, &["report", "r.json", "--out", "again", "--force"]);
                assert_eq!(r.code, 0, "{case}: {r:?}");
                assert_eq!(
                    read(&run.join("first/report.html")),
                    read(&run.join("again/report.html")),
                    "{case}: the redrawn page differs"
                );
            }
        }
    }
    // Every model with at least the four ways that need no frame, and the overflowing test
    // value met (it is what failed to read back).
    assert!(cases >= 5 * 4 * 3, "{cases}");
    assert!(infinite_tests > 0);
}

/// Thin regions come with the planner's count and the command that plans them (issue 31):
/// 20 calibration poses leave the map above the noise floor; each advised `tau plan` command,
/// run here, chooses the number of poses the advice names.
#[test]
fn thin_region_advice_names_the_planners_count_and_its_command() {
    let d = temp_dir();
    demo(d.path(), "run", "2026");
    let run = d.path().join("run");
    let text = read(&run.join("measurements.csv"));
    let twenty: Vec<&str> = text.lines().take(21).collect();
    write(&run, "m20.csv", &(twenty.join("\n") + "\n"));
    let r = tau(
        &run,
        &[
            "calibrate",
            "--measurements",
            "m20.csv",
            "--validation",
            "validation.csv",
            "--error-model",
            "full",
            "--tracker-sigma-um",
            "10",
            "--encoder-sigma-um",
            "1",
            "--report",
            "rep",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let html = read(&run.join("rep/report.html"));
    let items: Vec<&str> = html
        .split("<li>")
        .skip(1)
        .filter(|l| l.contains("[thin-region]"))
        .collect();
    assert!(!items.is_empty(), "no thin region with 20 poses");
    let mut planned = 0;
    for item in items {
        let Some(k) = item.find("the planner reaches it there with ") else {
            continue;
        };
        let rest = &item[k + "the planner reaches it there with ".len()..];
        let count: usize = rest.split(' ').next().unwrap().parse().unwrap();
        let command = &rest[rest.find("): ").unwrap() + 3..rest.find("; measure").unwrap()];
        let args: Vec<&str> = command.split(' ').collect();
        assert_eq!(args[..2], ["tau", "plan"]);
        let r = tau(&run, &args[1..]);
        assert_eq!(r.code, 0, "{command}: {r:?}");
        let out = args[args.iter().position(|a| *a == "--output").unwrap() + 1];
        let poses = read(&run.join(out)).lines().count() - 1;
        assert_eq!(poses, count, "{command}");
        planned += 1;
    }
    assert!(planned > 0);
}
