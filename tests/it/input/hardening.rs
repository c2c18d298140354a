//! What a hostile tester found (issue 28): a reference is never replaced by its own check, and
//! every command that prints exits 3 with one line when standard output fails.
//!
//! The reference is named as the output, its difference image or `--diff`, also through a symlink
//! or `./`; standard output is a full device or a closed pipe.

use crate::common;

use common::{assert_error, bin, golden, tmp};
use std::process::{Output, Stdio};

/// A small scene rendered to `name` in this test's folder.
fn rendered(name: &str) -> std::path::PathBuf {
    let path = tmp(name);
    let o = bin()
        .args(["render"])
        .arg(golden("cardinal_tension.json"))
        .arg("-o")
        .arg(&path)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", common::stderr(&o));
    path
}

#[test]
fn a_reference_is_never_replaced_by_its_own_check() {
    if common::gpu().is_none() {
        return;
    }
    let reference = rendered("hardening-ref.png");
    let before = std::fs::read(&reference).unwrap();
    let link = tmp("hardening-link.png");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&reference, &link).unwrap();
    let dotted = reference
        .parent()
        .unwrap()
        .join(".")
        .join("hardening-ref.png");
    // Another scene, so that the check would fail and write its difference image.
    let scene = golden("compare_kinds.json");
    for output in [&reference, &link, &dotted] {
        let o = bin()
            .arg("render")
            .arg(&scene)
            .arg("-o")
            .arg(output)
            .arg("--expect")
            .arg(&reference)
            .output()
            .unwrap();
        assert_error(&o, 2, "is the reference of --expect");
        assert_eq!(std::fs::read(&reference).unwrap(), before);
    }
    // The difference image beside the output may not be the reference either.
    let diff_named = tmp("hardening-out-difference.png");
    std::fs::copy(&reference, &diff_named).unwrap();
    let o = bin()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(tmp("hardening-out.png"))
        .arg("--expect")
        .arg(&diff_named)
        .output()
        .unwrap();
    assert_error(&o, 2, "the difference image");
    assert_eq!(std::fs::read(&diff_named).unwrap(), before);
    // `compare --diff` onto either input: refused, the input unchanged.
    let other = rendered("hardening-other.png");
    for diff in [&reference, &link, &other] {
        let o = bin()
            .arg("compare")
            .arg(&other)
            .arg(&reference)
            .arg("--diff")
            .arg(diff)
            .output()
            .unwrap();
        assert_error(&o, 2, "--diff");
        assert_eq!(std::fs::read(&reference).unwrap(), before);
    }
    // A difference image elsewhere is still written.
    let o = bin()
        .arg("compare")
        .arg(&other)
        .arg(&reference)
        .arg("--max-channel-diff")
        .arg("0")
        .arg("--max-pixels")
        .arg("0")
        .arg("--diff")
        .arg(tmp("hardening-diff.png"))
        .output()
        .unwrap();
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1));
}

/// `args` run with standard output on a full device.
fn into_full_device(args: &[&str]) -> Output {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    bin()
        .args(args)
        .stdout(Stdio::from(full))
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

#[test]
fn commands_that_print_fail_cleanly_when_standard_output_does() {
    for args in [
        &["schema"][..],
        &["kinds"],
        &["--help"],
        &["render", "--help"],
    ] {
        let o = into_full_device(args);
        assert_error(&o, 3, "writing standard output");
    }
    let a = golden("cardinal_tension.png");
    let a = a.to_str().unwrap();
    let o = into_full_device(&["compare", a, a]);
    assert_error(&o, 3, "writing standard output");
    // A closed pipe: its reader is gone before the command starts.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = bin()
        .args(["schema"])
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_error(&o, 3, "writing standard output");
    if common::gpu().is_some() {
        let args = [
            "bench", "--curves", "100", "--runs", "1", "--no-cpu", "--json",
        ];
        let o = into_full_device(&args);
        assert_error(&o, 3, "writing standard output");
    }
}
