//! The pieces of a scheme benchmark: variants as a cross product, the exact McNemar test
//! against hand-computed binomial tails, and `--shard auto` from each scheduler's variables.

use clearance::stress::{Shard, ShardError, band_of, mcnemar_exact, variants};
use std::collections::HashMap;

#[test]
fn variants_are_the_cross_product_first_key_slowest() {
    let v = variants(&[
        "controller.scheme=inequality,sign".into(),
        "controller.activation=step,smooth".into(),
    ])
    .unwrap();
    let names: Vec<&str> = v.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "scheme-inequality_activation-step",
            "scheme-inequality_activation-smooth",
            "scheme-sign_activation-step",
            "scheme-sign_activation-smooth"
        ]
    );
    assert_eq!(
        v[2].sets,
        ["controller.scheme=sign", "controller.activation=step"]
    );
    // Commas inside brackets and quotes belong to one value.
    let v = variants(&["obstacle.0.position=[0.5, 0, 1],[0.6, 0, 1]".into()]).unwrap();
    assert_eq!(v.len(), 2);
    assert_eq!(v[1].sets, ["obstacle.0.position=[0.6, 0, 1]"]);
    assert_eq!(v[0].name, "position-_0.5__0__1_");
    assert_eq!(variants(&[]).unwrap()[0].name, "base");
    for (bad, want) in [
        ("controller.scheme", "expected KEY=V1,V2"),
        ("controller.scheme=", "expected KEY=V1,V2"),
        ("controller.scheme=sign,,none", "value 2 is empty"),
    ] {
        let e = variants(&[bad.into()]).unwrap_err().to_string();
        assert!(e.contains(want), "{bad}: {e}");
    }
    let e = variants(&["a.b=1,2".into(), "a.b=3".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("varied twice"), "{e}");
    let e = variants(&["a.x=1".into(), "b.x=1".into()]);
    assert!(e.is_ok(), "different keys, different folders: {e:?}");
    let e = variants(&["a.x=\"1\",1".into()]).unwrap_err().to_string();
    assert!(e.contains("share the folder"), "{e}");
    // One value twice is refused before any folder name is made.
    let e = variants(&["controller.scheme=sign,none,sign".into()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("the value sign is given twice"), "{e}");
    // Keys the sweep sets itself for each seed cannot be varied.
    for key in ["stress.seed", "sim.noise_seed", "name"] {
        let e = variants(&[format!("{key}=1,2")]).unwrap_err().to_string();
        assert!(e.contains(&format!("{key} cannot be varied")), "{key}: {e}");
    }
}

#[test]
fn a_shard_parses_from_k_slash_m_within_its_limits() {
    assert_eq!("1/4".parse(), Ok(Shard { index: 1, count: 4 }));
    assert_eq!(" 0 / 1 ".parse(), Ok(Shard::WHOLE));
    for bad in ["4/4", "1/0", "x/2", "1", "-1/2", "1/2/3"] {
        let e = bad.parse::<Shard>().unwrap_err();
        assert!(matches!(e, ShardError::Syntax { .. }), "{bad}: {e:?}");
        assert!(e.to_string().contains("expected K/M with 0 ≤ K < M"), "{e}");
    }
    let e = "0/1000000000000".parse::<Shard>().unwrap_err();
    assert!(e.to_string().contains("at most 100000"), "{e}");
    assert_eq!(Shard::new(3, 4).unwrap().to_string(), "3/4");
    assert!(Shard::new(3, 4).unwrap().holds(7) && !Shard::new(3, 4).unwrap().holds(8));
}

#[test]
fn mcnemar_exact_is_the_two_sided_binomial_tail() {
    // n = 5 discordant seeds all one way: 2 · (1/2)^5.
    assert_eq!(mcnemar_exact(0, 5), 2.0 / 32.0);
    assert_eq!(mcnemar_exact(5, 0), 2.0 / 32.0);
    // (1, 9): 2 · (C(10,0) + C(10,1)) / 2^10 = 22/1024.
    assert!((mcnemar_exact(1, 9) - 22.0 / 1024.0).abs() < 1e-15);
    // (2, 8): 2 · (1 + 10 + 45) / 1024 = 112/1024.
    assert!((mcnemar_exact(2, 8) - 112.0 / 1024.0).abs() < 1e-15);
    // An even split, or none, is no evidence.
    assert_eq!(mcnemar_exact(3, 3), 1.0);
    assert_eq!(mcnemar_exact(0, 0), 1.0);
    // Thousands of seeds stay finite: (400, 600) is far in the tail.
    let p = mcnemar_exact(400, 600);
    assert!(p > 0.0 && p < 1e-9, "{p}");
}

#[test]
fn speed_bands_are_the_benchmarks() {
    assert_eq!(band_of(0.0), 0);
    assert_eq!(band_of(0.2), 0);
    assert_eq!(band_of(0.2001), 1);
    assert_eq!(band_of(0.5), 1);
    assert_eq!(band_of(0.75), 2);
    assert_eq!(band_of(1.0), 2);
    assert_eq!(band_of(1.4), 3);
}

#[test]
fn shard_auto_reads_slurm_arrays_and_kubernetes_indexed_jobs() {
    let env = |pairs: &[(&str, &str)]| {
        let m: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k: &str| m.get(k).cloned()
    };
    // Slurm, --array=0-3
    assert_eq!(
        Shard::from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "4")
            ]),
            None
        ),
        Ok(Shard::new(2, 4).unwrap())
    );
    // Slurm, --array=1-4: index counted from the array's first task
    assert_eq!(
        Shard::from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "4"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_MIN", "1")
            ]),
            None
        ),
        Ok(Shard::new(3, 4).unwrap())
    );
    // Kubernetes: index from the Job, count from the flag or the variable
    assert_eq!(
        Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "5")]), Some(8)),
        Ok(Shard::new(5, 8).unwrap())
    );
    assert_eq!(
        Shard::from_env(
            env(&[
                ("JOB_COMPLETION_INDEX", "0"),
                ("CLEARANCE_SHARD_COUNT", "3")
            ]),
            None
        ),
        Ok(Shard::new(0, 3).unwrap())
    );
    for (vars, count, want) in [
        (vec![], None, "no scheduler found"),
        (
            vec![("JOB_COMPLETION_INDEX", "1")],
            None,
            "pass --shard-count N",
        ),
        (
            vec![("JOB_COMPLETION_INDEX", "4")],
            Some(4),
            "expected 0 ≤ index < count",
        ),
        (
            vec![("SLURM_ARRAY_TASK_ID", "1")],
            None,
            "SLURM_ARRAY_TASK_COUNT is not",
        ),
        (
            vec![
                ("SLURM_ARRAY_TASK_ID", "x"),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
            ],
            None,
            "not a whole number",
        ),
    ] {
        let e = Shard::from_env(env(&vars), count).unwrap_err().to_string();
        assert!(e.contains(want), "{vars:?}: {e}");
    }
    // Both schedulers' variables: agreeing, one shard; contradicting, refused naming both.
    let both = |k8s: &str| {
        Shard::from_env(
            env(&[
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("JOB_COMPLETION_INDEX", k8s),
                ("CLEARANCE_SHARD_COUNT", "4"),
            ]),
            None,
        )
    };
    assert_eq!(both("2"), Ok(Shard::new(2, 4).unwrap()));
    let e = both("3").unwrap_err();
    assert!(matches!(e, ShardError::Contradictory { .. }), "{e:?}");
    let e = e.to_string();
    for want in [
        "SLURM_ARRAY_TASK_ID",
        "JOB_COMPLETION_INDEX",
        "shard 2/4",
        "index 3 of 4",
    ] {
        assert!(e.contains(want), "{want}: {e}");
    }
    let e = Shard::from_env(
        env(&[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "2"),
            ("JOB_COMPLETION_INDEX", "1"),
        ]),
        Some(3),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("disagree") && e.contains("index 1 of 3"), "{e}");
}
