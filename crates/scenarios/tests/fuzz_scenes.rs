//! Property tests of the scene reader, seeded: any byte string, and the fixtures mutated
//! byte by byte and value by value, is read and validated without a panic and in bounded
//! time; what is accepted is also estimated ([`Scene::resources`]) and, when small, built.
//! A failure names its seed, to be kept as a named regression test.
//! `TALUS_PROPERTY_CASES` sets the number of cases (the ignored `*_long` variant runs many
//! more).

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use talus_scenarios::scene::Scene;

/// The number of cases: `TALUS_PROPERTY_CASES`, else `default`.
fn cases(default: u64) -> u64 {
    std::env::var("TALUS_PROPERTY_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn fixtures() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect()
}

/// Values that break things: extremes, non-numbers, wrong types.
const NASTY: &[&str] = &[
    "0",
    "-0.0",
    "-1",
    "1e-300",
    "1e300",
    "-1e300",
    "nan",
    "inf",
    "-inf",
    "1e-12",
    "1e12",
    "\"x\"",
    "[]",
    "[[]]",
    "{}",
    "true",
    "0.5",
    "90.0",
    "1e7",
    "2000000000",
    "[0.0]",
    "[[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]",
    "[1e300, 1e300]",
];

/// A mutation of `text`.
fn mutate(rng: &mut ChaCha8Rng, text: &str) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for _ in 0..rng.random_range(1..6) {
        if bytes.is_empty() {
            break;
        }
        let i = rng.random_range(0..bytes.len());
        match rng.random_range(0..6) {
            // Flip a byte.
            0 => bytes[i] = rng.random(),
            // Delete a run.
            1 => {
                let end = (i + rng.random_range(1..40)).min(bytes.len());
                bytes.drain(i..end);
            }
            // Duplicate a line.
            2 => {
                let start = bytes[..i]
                    .iter()
                    .rposition(|&b| b == b'\n')
                    .map_or(0, |k| k + 1);
                let end = bytes[i..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .map_or(bytes.len(), |k| i + k + 1);
                let line = bytes[start..end].to_vec();
                bytes.splice(end..end, line);
            }
            // Replace a value (after an `=`) with a nasty one.
            _ => {
                let text = String::from_utf8_lossy(&bytes).into_owned();
                let eqs: Vec<usize> = text.match_indices(" = ").map(|(k, _)| k + 3).collect();
                if eqs.is_empty() {
                    continue;
                }
                let at = eqs[rng.random_range(0..eqs.len())];
                let end = text[at..]
                    .find(['\n', ',', '}', '#'])
                    .map_or(text.len(), |k| at + k);
                let value = NASTY[rng.random_range(0..NASTY.len())];
                let mut s = text;
                s.replace_range(at..end, value);
                bytes = s.into_bytes();
            }
        }
    }
    bytes
}

/// What became of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    /// Not TOML, or not a scene.
    Refused,
    /// A valid scene, estimated (and built when small).
    Accepted,
}

/// Reads, validates and (when accepted) estimates and maybe builds `bytes`, in bounded time.
fn scene_case(seed: u64, bytes: &[u8]) -> Outcome {
    let start = Instant::now();
    let text = String::from_utf8_lossy(bytes);
    let outcome = std::panic::catch_unwind(|| match Scene::check_toml_str(&text) {
        Ok(scene) => {
            // Accepted: it is estimated, a small scene builds or says why, and it writes back
            // as the same scene.
            if let Ok(needs) = scene.resources()
                && needs.particles <= 3_000
            {
                let _ = scene.build();
            }
            let back = Scene::from_toml_str(&scene.to_toml_string().unwrap()).unwrap();
            assert_eq!(back, scene);
            Outcome::Accepted
        }
        Err(problems) => {
            assert!(!problems.is_empty());
            Outcome::Refused
        }
    });
    let Ok(outcome) = outcome else {
        panic!("seed {seed}: panicked on\n{text}");
    };
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "seed {seed}: took {:?} on\n{text}",
        start.elapsed()
    );
    outcome
}

#[test]
fn any_byte_string_is_read_without_a_panic() {
    for seed in 0..cases(2_000) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(0..200);
        let bytes: Vec<u8> = (0..n)
            .map(|_| {
                // Mostly TOML's own characters, so that some strings parse.
                const ALPHABET: &[u8] = b"[]{}=.,\"'#\n abcdefghijklmnopqrstuvwxyz_0123456789-+e";
                if rng.random_bool(0.9) {
                    ALPHABET[rng.random_range(0..ALPHABET.len())]
                } else {
                    rng.random()
                }
            })
            .collect();
        scene_case(seed, &bytes);
    }
}

#[test]
fn mutated_fixtures_are_read_and_validated_without_a_panic() {
    let fixtures = fixtures();
    let n = cases(400);
    let mut accepted = 0;
    for seed in 0..n {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let text = &fixtures[rng.random_range(0..fixtures.len())];
        let bytes = mutate(&mut rng, text);
        accepted += usize::from(scene_case(seed, &bytes) == Outcome::Accepted);
    }
    eprintln!("{accepted} of {n} mutated fixtures accepted");
    // The mutations must exercise both outcomes.
    assert!(accepted > 0 && accepted < n as usize, "{accepted} of {n}");
}

#[test]
#[ignore = "long: 100,000 cases of each"]
fn scene_reader_long() {
    let fixtures = fixtures();
    for seed in 1_000_000..1_100_000 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let text = &fixtures[rng.random_range(0..fixtures.len())];
        scene_case(seed, &mutate(&mut rng, text));
        let bytes: Vec<u8> = (0..rng.random_range(0..300))
            .map(|_| rng.random())
            .collect();
        scene_case(seed, &bytes);
    }
}
