//! Same inputs and seed give byte-identical results, whatever the number of threads.

use tau_tests::{tau, tau_env, temp_dir, write};

#[test]
fn result_json_is_byte_identical_on_1_and_2_threads() {
    let d = temp_dir();
    let mut poses = String::from("x,y,z\n");
    for i in 0..24 {
        let f = i as f64;
        poses += &format!(
            "{},{},{}\n",
            0.95 + 0.04 * f,
            -0.08 + 0.02 * ((i * 7) % 24) as f64,
            0.92 + 0.02 * ((i * 5) % 24) as f64
        );
    }
    write(d.path(), "poses.csv", &poses);
    let r = tau(
        d.path(),
        &[
            "simulate",
            "--poses",
            "poses.csv",
            "--seed",
            "4",
            "--output",
            "m.csv",
        ],
    );
    assert_eq!(r.code, 0, "{r:?}");
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        // The same command in two folders: the result records the command line.
        let dir = d.path().join(format!("t{threads}"));
        std::fs::create_dir(&dir).unwrap();
        let out = "r.json";
        let r = tau_env(
            &dir,
            &[
                "calibrate",
                "--measurements",
                "../m.csv",
                "--solver",
                "hybrid",
                "--restarts",
                "6",
                "--seed",
                "9",
                "--output",
                out,
            ],
            &[("RAYON_NUM_THREADS", threads)],
        );
        assert_eq!(r.code, 0, "{r:?}");
        outputs.push(std::fs::read(dir.join(out)).unwrap());
    }
    assert!(outputs[0].len() > 1000);
    assert!(
        outputs[0] == outputs[1],
        "result.json differs between 1 and 2 threads"
    );
    // The restarts really ran: six runs are recorded.
    let v: serde_json::Value = serde_json::from_slice(&outputs[0]).unwrap();
    assert_eq!(v["stats"]["runs"], 6);
    assert_eq!(v["stats"]["run_values"].as_array().unwrap().len(), 6);
}
