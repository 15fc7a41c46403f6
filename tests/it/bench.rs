//! `fluorender bench --quick` runs and writes its results, charts and report.

use crate::support::{run, scratch, skip_or_fail, text};

#[test]
fn quick_bench_writes_results_charts_and_report() {
    let dir = scratch("bench_quick");
    let o = run(&["bench", "--quick", "--out", dir.to_str().unwrap()], &[]);
    if !o.status.success() {
        skip_or_fail(&format!("bench failed: {}", text(&o)));
        return;
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(v["schema"], 1);
    assert!(v["date"].as_str().unwrap().starts_with("20"));
    assert!(v["machine"]["logical_cpus"].as_u64().unwrap() >= 1);
    let r = &v["suites"]["render"];
    assert!(r["gl_renderer"].as_str().is_some());
    let rows = r["channels"].as_array().unwrap();
    assert!(rows.len() >= 2);
    for row in rows {
        assert!(row["full_ms"].as_f64().unwrap() > 0.0);
        assert!(row["fragments"].as_u64().unwrap() > 0);
    }
    // More channels cost more fragments.
    assert!(rows[1]["fragments"].as_u64() > rows[0]["fragments"].as_u64());
    // Error falls as the sample rate rises towards the reference.
    let err: Vec<f64> = r["sample_rate_error"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["rms_error"].as_f64().unwrap())
        .collect();
    assert!(err.windows(2).all(|w| w[1] < w[0]), "{err:?}");
    // The optional stages: each ran; scaling z × 2 draws more slices than plain.
    let feats = r["features"].as_array().unwrap();
    assert_eq!(feats.len(), 4);
    assert!(feats.iter().all(|f| f["ms"].as_f64().unwrap() > 0.0));
    assert!(feats[2]["slices"].as_u64() > feats[0]["slices"].as_u64());
    // Empty-space clipping side by side: 1, 8, 32 channels, clipped frames shade fewer
    // fragments than whole bricks.
    let clip = r["empty_space_clip"].as_array().unwrap();
    assert_eq!(clip.len(), 3);
    for c in clip {
        assert!(c["ms_clipped"].as_f64().unwrap() > 0.0 && c["ms_full"].as_f64().unwrap() > 0.0);
        assert!(
            c["fragments_full_over_clipped"].as_f64().unwrap() > 1.2,
            "{c}"
        );
    }
    assert!(r["fill_ceiling_fragments_per_s"].as_f64().unwrap() > 0.0);
    let frac = r["fraction_of_ceiling"].as_f64().unwrap();
    assert!(frac > 0.0 && frac < 1.5, "{frac}");
    for f in [
        "render_channels.svg",
        "render_error_vs_ms.svg",
        "render_empty_space.svg",
        "index.html",
    ] {
        let s = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(s.len() > 500, "{f} too small");
    }
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("render_channels.svg") && html.contains("<table>"));
}
