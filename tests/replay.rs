//! `kumitate simulate` is bounded and checks what it replays (the reliability
//! issue): trajectory.csv is limited by the plan's end, the steps must place
//! each part once, in time order, with transfers that take time, the scene
//! file must be a scene (and an error never quotes a file that is not), the
//! digests plan.json records must match, and `--time-limit` stops a replay.

use crate::bad_inputs::{expect_input, home_trajectory, PlanFixture};
use crate::cli::{assert_bad_input, assert_no_panic, kumitate, text};
use crate::scene_validation::{scene_text, CUBE};
use kumitate::output::sha256::sha256_hex;
use kumitate::robot::Robot;
use kumitate::sim::schedule::{Marks, Moment, Schedule};
use serde_json::{json, Value};
use std::time::{Duration, Instant};

/// The segment kinds of a step, in order (docs/outputs.md, without the Cartesian lines).
const KINDS: [&str; 7] = ["preshape", "transit", "grasp", "transfer", "release", "retreat", "transit"];

/// A step of `part` by the left arm whose seven segments take `length` s each from `start` s.
fn step(part: &str, start: f64, length: f64) -> Value {
    let at = |k: usize| ((start + k as f64 * length) * 1e9).round() / 1e9;
    let segments: Vec<Value> = KINDS.iter().enumerate().map(|(k, kind)| json!({ "kind": kind, "start_s": at(k), "end_s": at(k + 1) })).collect();
    json!({ "part": part, "arm": "left", "segments": segments })
}

fn robot() -> Robot {
    Robot::load(&Robot::bundled_path()).unwrap_or_else(|e| panic!("{e}"))
}

/// The fixture with a second 30 mm cube "b" in its scene, and `steps`
/// with a trajectory of `rows` samples at home.
fn two_cubes(name: &str, steps: Vec<Value>, rows: usize) -> PlanFixture {
    let mut fixture = PlanFixture::new(name);
    let second = "\n[[part]]\nname = \"b\"\npolycube = { cube = 30.0, cells = [[1, 0, 0]] }\ndensity = 700.0\n";
    std::fs::write(fixture.dir.join("scene.toml"), scene_text(&format!("{CUBE}{second}"))).unwrap();
    fixture.doc["steps"] = json!(steps);
    fixture.csv = home_trajectory(&robot(), rows);
    fixture
}

/// Records the digests `kumitate plan` writes (as of the files on disk and the fixture's csv).
fn with_digests(fixture: &mut PlanFixture) {
    let scene = std::fs::read(fixture.dir.join("scene.toml")).unwrap();
    fixture.doc["scene_sha256"] = json!(sha256_hex(&scene));
    fixture.doc["trajectory_sha256"] = json!(sha256_hex(fixture.csv.as_bytes()));
}

// ---------------------------------------------------------------- bounded by the plan

#[test]
fn a_300000_row_trajectory_is_refused_by_its_size_before_it_is_read() {
    // The fixture's plan ends at 0.07 s: 3000 s of samples are not simulated
    // (that took 27 to 45 s) but refused at once.
    let mut fixture = PlanFixture::new("replay_300k_rows");
    fixture.csv = home_trajectory(&robot(), 300_000);
    fixture.write();
    let started = Instant::now();
    expect_input(fixture.simulate(), &["trajectory.csv", "size", "the plan ends at 0.070 s", "9 rows"]);
    assert!(started.elapsed() < Duration::from_secs(10), "refused in {:?}", started.elapsed());
}

#[test]
fn rows_past_the_plans_end_are_an_error_at_the_first_such_row() {
    let mut fixture = PlanFixture::new("replay_rows_past_end");
    // The plan ends at 0.07 s (row 8); one sample past it is allowed.
    fixture.csv = home_trajectory(&robot(), 9);
    fixture.write().simulate().unwrap_or_else(|e| panic!("one sample past the end: {e}"));
    fixture.csv = home_trajectory(&robot(), 12);
    fixture.write();
    expect_input(fixture.simulate(), &["trajectory.csv", "line 11", "more than 9 rows", "last segment's end_s"]);
    // Through the command line: exit 2.
    assert_bad_input(&kumitate(&["simulate", fixture.plan().to_str().unwrap()]), "trajectory.csv", &["line 11"]);
}

#[test]
fn the_trajectory_must_be_sampled_at_100_hz() {
    // Rows 20 ms apart (50 Hz): the simulation would play them twice as fast.
    let mut fixture = PlanFixture::new("replay_rate");
    let rows: Vec<String> = home_trajectory(&robot(), 8)
        .lines()
        .enumerate()
        .map(|(k, line)| if k == 0 { line.to_string() } else { format!("{}{}", (k - 1) as f64 * 0.02, &line[line.find(',').unwrap()..]) })
        .collect();
    fixture.csv = rows.join("\n") + "\n";
    fixture.write();
    expect_input(fixture.simulate(), &["trajectory.csv", "line 3", "0.01 s apart", "100 Hz"]);
}

#[test]
fn a_cell_never_takes_more_bytes_than_the_size_limit_allows() {
    // The size limit assumes MAX_CELL_BYTES a number: f64 Display's longest.
    for v in [f64::MAX, -f64::MAX, f64::MIN_POSITIVE, -f64::MIN_POSITIVE, -5e-324, -1.2345678901234567e-300, -0.1 - 0.2] {
        let cell = format!("{v}");
        assert!(cell.len() as u64 <= kumitate::report::replay::MAX_CELL_BYTES, "{} bytes: {v:e}", cell.len());
    }
}

// ---------------------------------------------------------------- the steps

#[test]
fn twenty_thousand_zero_length_steps_are_refused() {
    // Replayed, they took 376 s and 24 GB before being killed.
    let mut fixture = PlanFixture::new("replay_20000_steps");
    let mut steps = vec![step("a", 0.0, 0.01)];
    steps.extend((0..20_000).map(|_| step("a", 0.07, 0.0)));
    fixture.doc["steps"] = json!(steps);
    fixture.write();
    let started = Instant::now();
    expect_input(fixture.simulate(), &["plan.json", "steps[1]", "transfer has no length"]);
    assert!(started.elapsed() < Duration::from_secs(20), "refused in {:?}", started.elapsed());
}

#[test]
fn a_part_placed_twice_is_refused() {
    let fixture = two_cubes("replay_placed_twice", vec![step("a", 0.0, 0.01), step("a", 0.07, 0.01)], 15);
    fixture.write();
    expect_input(fixture.simulate(), &["plan.json", "steps[1].part", "part \"a\" is placed again", "steps[0]"]);
    assert_bad_input(&kumitate(&["simulate", fixture.plan().to_str().unwrap()]), "plan.json", &["steps[1].part"]);
}

#[test]
fn two_parts_one_after_the_other_are_replayed() {
    let fixture = two_cubes("replay_two_steps", vec![step("a", 0.0, 0.01), step("b", 0.07, 0.01)], 15);
    let report = fixture.write().simulate().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.steps.iter().map(|v| v.part.as_str()).collect::<Vec<_>>(), ["a", "b"]);
}

#[test]
fn steps_and_segments_out_of_time_order_are_refused() {
    // Step 1 starts at 0.05 s, before step 0 ends (0.07 s); its transfer (from
    // 0.08 s) starts after, which was all that was checked.
    let fixture = two_cubes("replay_overlapping_steps", vec![step("a", 0.0, 0.01), step("b", 0.05, 0.01)], 13);
    fixture.write();
    expect_input(fixture.simulate(), &["plan.json", "steps[1].segments", "before step 0 ends"]);
    // The preshape after the transit that follows it.
    let mut fixture = PlanFixture::new("replay_segments_out_of_order");
    fixture.doc["steps"][0]["segments"][0] = json!({ "kind": "preshape", "start_s": 0.01, "end_s": 0.02 });
    fixture.doc["steps"][0]["segments"][1] = json!({ "kind": "transit", "start_s": 0.0, "end_s": 0.01 });
    fixture.write();
    expect_input(fixture.simulate(), &["plan.json", "steps[0].segments[1]", "transit starts at 0 s", "time order"]);
}

#[test]
fn a_transfer_of_no_time_is_refused() {
    for end in [0.03, 0.034] {
        let mut fixture = PlanFixture::new("replay_zero_transfer");
        fixture.doc["steps"][0]["segments"][3]["end_s"] = json!(end);
        fixture.write();
        expect_input(fixture.simulate(), &["plan.json", "steps[0].segments", "transfer has no length", "placed without being carried"]);
    }
}

// ---------------------------------------------------------------- files plan.json names

/// Files that are not scenes, each with words that must not appear in an error.
fn not_scenes() -> Vec<(&'static str, &'static str, [&'static str; 2])> {
    vec![
        ("secret.env", "API_TOKEN=hunter2-0123\nPASSWORD: swordfish\n", ["hunter2", "API_TOKEN"]),
        ("secret.toml", "token = \"hunter2\"\n[server]\npassword = \"swordfish\"\n", ["hunter2", "token"]),
        ("schema.toml", "schema = \"hunter2\"\nname = \"swordfish\"\n", ["hunter2", "swordfish"]),
        ("later.toml", "[server]\nhost = \"hunter2\"\nthis is not toml\n", ["hunter2", "this is not"]),
    ]
}

#[test]
fn a_scene_file_that_is_not_a_scene_is_never_quoted() {
    let mut fixture = PlanFixture::new("replay_not_a_scene");
    for (name, content, secrets) in not_scenes() {
        let path = fixture.dir.join(name);
        std::fs::write(&path, content).unwrap();
        fixture.doc["scene_file"] = json!(path.display().to_string());
        fixture.write();
        let message = expect_input(fixture.simulate(), &[name, "not a kumitate scene"]);
        let out = kumitate(&["check", path.to_str().unwrap()]);
        assert_bad_input(&out, name, &["not a kumitate scene"]);
        for secret in secrets {
            assert!(!message.contains(secret), "{name}: {message}");
            assert!(!text(&out.stderr).contains(secret), "{name}: {}", text(&out.stderr));
        }
    }
    // A device is not read (it could be endless).
    fixture.doc["scene_file"] = json!("/dev/zero");
    fixture.write();
    let out = kumitate(&["simulate", fixture.plan().to_str().unwrap()]);
    assert_bad_input(&out, "/dev/zero", &["not a regular file"]);
}

#[test]
fn a_scene_with_a_syntax_error_still_names_its_line() {
    let dir = crate::common::scratch("replay_scene_syntax");
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene_text(CUBE).replace("density = 700.0", "density 700.0")).unwrap();
    expect_input(kumitate::scene::load(&path), &["scene.toml", "line 8", "`density 700.0`"]);
}

#[test]
fn a_robot_file_other_than_the_scenes_robot_is_refused_unread() {
    let mut fixture = PlanFixture::new("replay_other_robot");
    let secret = fixture.dir.join("robot.toml");
    std::fs::write(&secret, "name = \"hunter2\"\nurdf = \"/etc/passwd\"\n").unwrap();
    fixture.doc["robot_file"] = json!(secret.display().to_string());
    fixture.write();
    let message = expect_input(fixture.simulate(), &["plan.json", "robot_file", "the scene's robot is bundled:"]);
    assert!(!message.contains("hunter2"), "{message}");
}

// ---------------------------------------------------------------- digests

#[test]
fn sha256_gives_the_standard_digests() {
    let a = |n: usize| vec![b'a'; n];
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (vec![], "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"),
        (b"abc".to_vec(), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"),
        (b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq".to_vec(), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"),
        // Around the padding's block boundaries (55, 56, 63, 64 bytes...).
        (a(55), "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318"),
        (a(56), "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a"),
        (a(63), "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34"),
        (a(64), "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb"),
        (a(65), "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0"),
        (a(119), "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb"),
        (a(120), "2f3d335432c70b580af0e8e1b3674a7c020d683aa5f73aaaedfdc55af904c21c"),
        (a(1_000_000), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"),
    ];
    for (bytes, digest) in cases {
        assert_eq!(sha256_hex(&bytes), digest, "{} bytes", bytes.len());
    }
}

#[test]
fn a_plan_with_digests_refuses_changed_files() {
    let mut fixture = PlanFixture::new("replay_digests");
    with_digests(&mut fixture);
    let replayed = fixture.write().replay().unwrap_or_else(|e| panic!("{e}"));
    assert!(replayed.unchecked.is_empty(), "{:?}", replayed.unchecked);
    // trajectory.csv edited, still a valid trajectory: refused.
    let edited = fixture.csv.replacen(",0.085,0.085\n", ",0.08,0.085\n", 2);
    std::fs::write(fixture.dir.join("trajectory.csv"), &edited).unwrap();
    expect_input(fixture.simulate(), &["plan.json", "trajectory_sha256", "trajectory.csv changed since the plan was written"]);
    assert_bad_input(&kumitate(&["simulate", fixture.plan().to_str().unwrap()]), "plan.json", &["trajectory_sha256", "changed since the plan was written"]);
    // The scene edited (a comment): refused.
    fixture.write();
    let scene = fixture.dir.join("scene.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, format!("{text}# edited\n")).unwrap();
    expect_input(fixture.simulate(), &["plan.json", "scene_sha256", "the scene file changed since the plan was written"]);
    std::fs::write(&scene, text).unwrap();
    // A digest that is not one.
    for bad in [json!("abc"), json!(7), json!(sha256_hex(b"x").to_uppercase())] {
        let mut doc = fixture.doc.clone();
        doc["trajectory_sha256"] = bad;
        std::fs::write(fixture.plan(), doc.to_string()).unwrap();
        expect_input(fixture.simulate(), &["plan.json", "trajectory_sha256", "not a SHA-256 digest"]);
    }
}

#[test]
fn a_plan_without_digests_is_replayed_with_a_note() {
    let fixture = PlanFixture::new("replay_no_digests");
    let replayed = fixture.write().replay().unwrap_or_else(|e| panic!("{e}"));
    let notes = replayed.unchecked.join("\n");
    assert!(notes.contains("no scene_sha256") && notes.contains("no trajectory_sha256"), "{notes}");
    let out = kumitate(&["simulate", fixture.plan().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "the fixture's step fails verification: {}", text(&out.stderr));
    assert!(text(&out.stderr).contains("note: plan.json records no trajectory_sha256"), "{}", text(&out.stderr));
}

// ---------------------------------------------------------------- the time limit

#[test]
fn simulate_stops_at_its_time_limit_and_leaves_plan_json_alone() {
    // 595 s of trajectory (about 5 s to simulate) and a limit of 0.3 s.
    let mut fixture = PlanFixture::new("replay_time_limit");
    fixture.doc["steps"] = json!([step("a", 0.0, 85.0)]);
    fixture.csv = home_trajectory(&robot(), 59_501);
    fixture.write();
    let before = std::fs::read(fixture.plan()).unwrap();
    let started = Instant::now();
    let out = kumitate(&["simulate", fixture.plan().to_str().unwrap(), "--time-limit", "0.3"]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("time limit of 0.3 s reached during the simulation") && stderr.contains("reading the plan"), "{stderr}");
    assert_no_panic(&stderr);
    assert!(started.elapsed() < Duration::from_secs(3), "stopped after {:?}", started.elapsed());
    assert_eq!(std::fs::read(fixture.plan()).unwrap(), before, "plan.json is not rewritten");
    for bad in ["0", "nan"] {
        let out = kumitate(&["simulate", fixture.plan().to_str().unwrap(), "--time-limit", bad]);
        assert_eq!(out.status.code(), Some(2), "--time-limit {bad}: {}", text(&out.stderr));
    }
}

// ---------------------------------------------------------------- the schedule

#[test]
fn the_schedule_hands_out_each_samples_moments_as_a_scan_of_every_step_finds_them() {
    let mut rng = kumitate::random::Rng::new(7);
    let mut pick = |n: usize| (rng.uniform() * n as f64) as usize;
    let samples = 300;
    let marks: Vec<Marks> = (0..40)
        .map(|_| {
            let mut t = [0; 10].map(|_| pick(samples));
            t.sort();
            let side = [None, Some(0), Some(1)][pick(3)];
            Marks { side, wake: t[0], held: (t[1], t[6]), transfer: (t[2], t[3]), insert: (t[4], t[5]), retreat: (t[7], t[8]), settled: t[9], giver: None }
        })
        .collect();
    let mut schedule = Schedule::new(&marks);
    for i in 0..samples {
        let now: Vec<_> = schedule.at(i).map(|k| schedule.event(k)).collect();
        assert!(now.iter().all(|e| e.sample == i));
        assert!(now.windows(2).all(|w| (w[0].step, w[0].moment) < (w[1].step, w[1].moment)), "in step order at {i}");
        for (s, m) in marks.iter().enumerate() {
            let has = |moment: Moment| now.iter().any(|e| e.step == s && e.moment == moment);
            let held = m.side.is_some() && m.held.0 < m.held.1;
            assert_eq!(has(Moment::Wakes), m.wake == i, "step {s} at {i}");
            assert_eq!(has(Moment::HoldStarts), held && m.held.0 == i, "step {s} at {i}");
            assert_eq!(has(Moment::HoldEnds), held && m.held.1 == i, "step {s} at {i}");
            assert_eq!(has(Moment::TransferStarts), m.transfer.0 == i);
            assert_eq!(has(Moment::TransferEnds), m.transfer.1 == i && m.transfer.1 > m.transfer.0);
            assert_eq!(has(Moment::InsertStarts), m.insert.0 == i);
            assert_eq!(has(Moment::Released), m.retreat.1 == i);
            assert_eq!(has(Moment::Settled), m.settled == i);
        }
    }
}
