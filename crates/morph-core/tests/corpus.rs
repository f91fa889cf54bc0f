//! The regression corpus (`tests/corpus/`): every input that once broke something (a
//! trap, a hang, a false success, a misleading message). Each problem file goes through
//! the `morph` CLI, each surface file through the readers; the rule checked is the one
//! the inputs broke: no panic, no hang, and exit 0 only with every number finite and
//! every frame valid. Add a file here whenever a new input fails.
#![cfg(not(target_arch = "wasm32"))]

use morph_core::surface::{parse_surface, SurfaceFormat};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn corpus() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    assert!(files.len() >= 12, "the corpus holds the hostile cases");
    files
}

/// Run `morph solve FILE --quiet` with a wall-clock bound; (exit code, stdout, stderr).
fn morph(args: &[&str], limit: Duration) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_morph"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let out = loop {
        if child.try_wait().unwrap().is_some() {
            break child.wait_with_output().unwrap();
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            panic!("morph {args:?} ran longer than {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let code = out.status.code().unwrap_or(-1);
    (code, String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

/// Every number of a JSON value is finite (serde writes NaN and ∞ as null).
fn no_nulls(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Null => false,
        serde_json::Value::Array(a) => a.iter().all(no_nulls),
        serde_json::Value::Object(o) => o.values().all(no_nulls),
        _ => true,
    }
}

/// The rule on one CLI run: no panic (exit 101), and exit 0 only with a valid result.
fn check_run(file: &Path, code: i32, stdout: &str, stderr: &str) {
    assert_ne!(code, 101, "{}: panicked: {stderr}", file.display());
    assert!(matches!(code, 0 | 1), "{}: exit {code}: {stderr}", file.display());
    if code == 0 {
        let path: serde_json::Value = serde_json::from_str(stdout).unwrap();
        assert!(no_nulls(&path), "{}: exit 0 with a non-finite number", file.display());
        assert_eq!(path["metrics"]["inverted_count"], 0, "{}: exit 0 with an inverted frame", file.display());
        assert_eq!(path["report"]["converged"], true, "{}", file.display());
    } else {
        assert!(stderr.starts_with("morph: "), "{}: {stderr}", file.display());
        assert!(!stderr.contains("morph: cancelled"), "{}: nobody cancelled: {stderr}", file.display());
    }
}

#[test]
fn problem_files_through_the_cli() {
    for file in corpus().iter().filter(|f| f.extension().is_some_and(|e| e == "json")) {
        let f = file.to_str().unwrap();
        // At 8 steps (the files' own step counts are kept by `hostile_cases_get_their_own_errors`
        // where they matter): the rule does not depend on the step count, the run time does.
        for cmd in ["solve", "linear"] {
            let (code, out, err) = morph(&[cmd, f, "--quiet", "--steps", "8"], Duration::from_secs(120));
            check_run(file, code, &out, &err);
        }
    }
}

/// The specific verdicts of the hostile cases.
#[test]
fn hostile_cases_get_their_own_errors() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let run = |name: &str| morph(&["solve", dir.join(name).to_str().unwrap(), "--quiet"], Duration::from_secs(60));
    // E = 1e300: refused up front as a material out of range, not a null gradient norm.
    let (code, _, err) = run("young-1e300-null-gradnorm.json");
    assert_eq!(code, 1);
    assert!(err.contains("bad material") && err.contains("Young's modulus"), "{err}");
    // A shell quad collapsed to a point: degenerate, like any other collapsed quad.
    let (code, _, err) = run("shell-quad-collapsed-to-point.json");
    assert_eq!(code, 1);
    assert!(err.contains("is degenerate"), "{err}");
    // Keys 29 orders of magnitude apart (once: exit 0 with a null energy and an inverted
    // quad). Solved in the problem's own units it is a uniform shrink: exit 0 only with
    // every number finite and every frame valid (`check_run`), else "not a valid morph".
    let file = dir.join("converged-but-energy-null.json");
    let (code, out, err) = morph(&["solve", file.to_str().unwrap()], Duration::from_secs(60));
    check_run(&file, code, &out, &err);
    assert!(code == 0 || err.contains("not a valid morph"), "{err}");
    // Coordinates of 1e-100: an undefined Hessian is named, it is not "cancelled".
    let (code, _, err) = run("cancelled-tiny-scale.json");
    if code == 1 {
        assert!(!err.contains("cancelled") && !err.contains("out of memory"), "{err}");
    }
}

#[test]
fn surface_files_through_the_readers() {
    for file in corpus() {
        let Some(format) = file.extension().and_then(|e| SurfaceFormat::from_name(e.to_str()?).ok()) else {
            continue;
        };
        let bytes = std::fs::read(&file).unwrap();
        let t0 = Instant::now();
        let r = parse_surface(&bytes, format);
        // The glTF bombs declare 20 M vertices without data: refused before allocating.
        // The PLY's 50 M-item elements have no properties (no data): skipped at no cost,
        // and its one real triangle is read (it took 2 s before).
        match format {
            SurfaceFormat::Ply => assert_eq!(r.map(|s| s.triangles.len()).ok(), Some(1), "{}", file.display()),
            _ => assert!(r.is_err(), "{}: a bomb is no surface", file.display()),
        }
        assert!(t0.elapsed() < Duration::from_millis(200), "{}: {:?}", file.display(), t0.elapsed());
    }
}

#[test]
fn the_cli_checks_the_size_before_reading() {
    // /dev/zero never ends: a bounded read refuses it at the limit, it does not exhaust memory.
    if Path::new("/dev/zero").exists() {
        let (code, _, err) = morph(&["solve", "/dev/zero"], Duration::from_secs(30));
        assert_eq!(code, 1);
        assert!(err.contains("input too large"), "{err}");
    }
    // A sparse 1 GiB file is refused from its length, without reading it.
    let dir = std::env::temp_dir().join(format!("morph-corpus-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let big = dir.join("big.json");
    std::fs::File::create(&big).unwrap().set_len(1 << 30).unwrap();
    let t0 = Instant::now();
    let (code, _, err) = morph(&["solve", big.to_str().unwrap()], Duration::from_secs(30));
    assert_eq!(code, 1);
    assert!(err.contains("input too large: 1073741824 bytes"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(5));
    // Invalid UTF-8 is reported with its position.
    let bad = dir.join("bad.json");
    std::fs::write(&bad, b"{\"format\":\n\"actual\xff-morph\"}").unwrap();
    let (code, _, err) = morph(&["solve", bad.to_str().unwrap()], Duration::from_secs(30));
    assert_eq!(code, 1);
    assert!(err.contains("offset 18") && err.contains("line 2"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Random byte edits and cuts of the corpus's surface files: each read ends fast, with a
/// surface or a named error (`MORPH_FUZZ_SCALE` multiplies the 300 cases).
#[test]
fn mutated_corpus_surfaces_are_fast() {
    let files: Vec<(Vec<u8>, SurfaceFormat)> = corpus()
        .into_iter()
        .filter_map(|f| {
            let format = SurfaceFormat::from_name(f.extension()?.to_str()?).ok()?;
            Some((std::fs::read(&f).ok()?, format))
        })
        .collect();
    let scale = std::env::var("MORPH_FUZZ_SCALE").ok().and_then(|v| v.parse::<u64>().ok()).unwrap_or(1);
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for _ in 0..300 * scale {
        let (mut bytes, format) = files[next() as usize % files.len()].clone();
        for _ in 0..1 + next() % 6 {
            let i = next() as usize % bytes.len();
            // Digits more often than not: they turn counts into larger counts.
            bytes[i] = if next() % 2 == 0 { b'0' + (next() % 10) as u8 } else { next() as u8 };
        }
        bytes.truncate(bytes.len() - next() as usize % (bytes.len() / 4 + 1));
        let t0 = Instant::now();
        let _ = parse_surface(&bytes, format);
        assert!(t0.elapsed() < Duration::from_millis(500), "{:?}: {:?}", String::from_utf8_lossy(&bytes), t0.elapsed());
    }
}

/// Messages name the culprit once, in 0-based numbering ("malformed surface surface" before).
#[test]
fn surface_messages_name_the_culprit() {
    use morph_core::surface::TriSurface;
    let e = TriSurface::new(vec![0.0, 0.0, 0.0, 1.0, f64::NAN, 0.0, 0.0, 1.0, 0.0], vec![[0, 1, 2]]).unwrap_err();
    assert_eq!(e.to_string(), "malformed surface: vertex 1 (0-based) has a non-finite coordinate");
    let ply = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 \xff\n";
    let e = parse_surface(ply, SurfaceFormat::Ply).unwrap_err();
    assert!(e.to_string().contains("at line 11") && e.to_string().contains("byte 164"), "{e}");
}
