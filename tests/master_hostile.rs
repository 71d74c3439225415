//! Hostile or broken archives and outputs: each refused with a message naming the FMU, the
//! entry or the file, exit status 1, no panic, nothing unpacked left behind.

use packed_fmu_tests::master::*;
use packed_fmu_tests::{Scratch, scratch};
use std::path::{Path, PathBuf};
use system_description::test_models::write_zip;

/// A variant of the Misbehaving FMU: `change` edits its entries. Its folder, which holds
/// the file as long as it lives, and the file.
fn variant(name: &str, change: impl FnOnce(&mut Vec<(String, Vec<u8>)>)) -> (Scratch, PathBuf) {
    variant_of(&misbehaving(), name, change)
}

fn set_binary(entries: &mut [(String, Vec<u8>)], bytes: Vec<u8>) {
    let binary = entries
        .iter_mut()
        .find(|(name, _)| name.starts_with("binaries/"))
        .unwrap();
    binary.1 = bytes;
}

/// Every `from` in the binary's constant data (`.rodata`, where the strings the FMI
/// functions return live; not the symbol versions' `GCC_4.2.0`) replaced by `to`, as long.
fn replace_in_binary(entries: &mut [(String, Vec<u8>)], from: &std::ffi::CStr, to: &std::ffi::CStr) {
    let (from, to) = (from.to_bytes_with_nul(), to.to_bytes_with_nul());
    assert_eq!(from.len(), to.len());
    let binary = &mut entries
        .iter_mut()
        .find(|(name, _)| name.starts_with("binaries/"))
        .unwrap()
        .1;
    let data = elf_section(binary, b".rodata");
    let starts: Vec<usize> = data
        .clone()
        .filter(|&i| binary[i..data.end].starts_with(from))
        .collect();
    assert!(!starts.is_empty(), "{from:?} is not in .rodata");
    for start in starts {
        binary[start..start + to.len()].copy_from_slice(to);
    }
}

/// The bytes of a 64-bit little-endian ELF file's section `name` (its section headers
/// and their names, as the ELF format lays them out).
fn elf_section(elf: &[u8], name: &[u8]) -> std::ops::Range<usize> {
    let number = |at: usize, size: usize| {
        let mut bytes = [0; 8];
        bytes[..size].copy_from_slice(&elf[at..at + size]);
        u64::from_le_bytes(bytes) as usize
    };
    assert_eq!(&elf[..5], b"\x7fELF\x02", "a 64-bit ELF file");
    let (headers, header_size, count, names) = (number(0x28, 8), number(0x3a, 2), number(0x3c, 2), number(0x3e, 2));
    let header = |index: usize| headers + index * header_size;
    let names_at = number(header(names) + 24, 8);
    (0..count)
        .map(header)
        .find(|&at| elf[names_at + number(at, 4)..].starts_with(&[name, b"\0"].concat()))
        .map(|at| number(at + 24, 8)..number(at + 24, 8) + number(at + 32, 8))
        .unwrap_or_else(|| panic!("no section {}", String::from_utf8_lossy(name)))
}

fn simulate(name: &str, fmu: &Path, extra: &[&str]) -> Outcome {
    let fmu = fmu.display().to_string();
    let mut args = vec!["simulate", fmu.as_str()];
    args.extend_from_slice(extra);
    cosim_in_fresh_tmpdir(name, &args)
}

/// Refused cleanly, with the message and without a panic.
fn assert_refused(outcome: &Outcome, message: &str) {
    outcome.assert_failed_cleanly_with(message);
    assert!(!outcome.stderr.contains("panicked"), "{}", outcome.stderr);
}

#[test]
fn a_binary_without_the_fmi_functions_is_refused_naming_them() {
    let (_dir, fmu) = variant("no-symbols", |entries| {
        set_binary(entries, std::fs::read("/lib/x86_64-linux-gnu/libm.so.6").unwrap())
    });
    let outcome = simulate("no-symbols", &fmu, &[]);
    assert_refused(
        &outcome,
        "binaries/linux64/Misbehaving.so does not export fmi2GetTypesPlatform, fmi2GetVersion, fmi2SetDebugLogging",
    );
    assert!(outcome.stderr.contains("fmi2DoStep"), "{}", outcome.stderr);
}

#[test]
fn a_binary_that_does_not_load_is_no_log_message() {
    let (_dir, fmu) = variant("not-elf", |entries| {
        set_binary(entries, b"not a shared library".to_vec())
    });
    let outcome = simulate("not-elf", &fmu, &[]);
    assert_refused(&outcome, "binaries/linux64/Misbehaving.so cannot be loaded: ");
    assert!(!outcome.stderr.contains("log message"), "{}", outcome.stderr);
}

#[test]
fn a_model_identifier_that_is_a_path_is_refused() {
    for identifier in ["/elsewhere/Misbehaving", "../Misbehaving"] {
        let (_dir, fmu) = variant("identifier", |entries| {
            let text = String::from_utf8(entries[0].1.clone()).unwrap();
            assert!(entries[0].0 == "modelDescription.xml");
            let changed = text.replace(
                "modelIdentifier=\"Misbehaving\"",
                &format!("modelIdentifier=\"{identifier}\""),
            );
            assert_ne!(changed, text);
            entries[0].1 = changed.into_bytes();
        });
        let outcome = simulate("identifier", &fmu, &[]);
        assert_refused(
            &outcome,
            &format!("modelIdentifier '{identifier}' is not a plain identifier (letters, digits, '_')"),
        );
    }
}

#[test]
fn symlink_and_escaping_entries_are_refused() {
    let (_dir, fmu) = variant("symlink", |_| {});
    let mut zip =
        zip::ZipWriter::new_append(std::fs::OpenOptions::new().read(true).write(true).open(&fmu).unwrap()).unwrap();
    zip.add_symlink(
        "resources/passwd",
        "/etc/passwd",
        zip::write::SimpleFileOptions::default(),
    )
    .unwrap();
    zip.finish().unwrap();
    assert_refused(
        &simulate("symlink", &fmu, &[]),
        "entry 'resources/passwd' is a symbolic link (refused)",
    );

    let (_dir, fmu) = variant("escape", |entries| {
        entries.push(("../../escaped.txt".into(), b"x".to_vec()))
    });
    assert_refused(
        &simulate("escape", &fmu, &[]),
        "entry '../../escaped.txt' would be written outside the FMU's folder",
    );
}

#[test]
fn unpacked_sizes_are_capped_per_entry_and_in_total() {
    let (_dir, fmu) = variant("bomb", |entries| {
        entries.push(("resources/a.bin".into(), vec![0; 3 << 20]));
        entries.push(("resources/b.bin".into(), vec![0; 3 << 20]));
    });
    let outcome = simulate("bomb-entry", &fmu, &["--max-entry-mib", "2"]);
    assert_refused(
        &outcome,
        "entry 'resources/a.bin' unpacks to more than 2097152 bytes (the limit per entry, --max-entry-mib)",
    );
    let outcome = simulate("bomb-total", &fmu, &["--max-unpacked-mib", "5"]);
    assert_refused(
        &outcome,
        "entry 'resources/b.bin' would bring the unpacked FMU past 5242880 bytes",
    );
    let outcome = simulate("bomb-fits", &fmu, &["--max-unpacked-mib", "8"]);
    assert_eq!(outcome.code, Some(0), "{}", outcome.stderr);
}

#[test]
fn a_folder_given_as_an_fmu_is_said_to_be_one() {
    let dir = scratch("folder-fmu");
    let outcome = simulate("folder-fmu", &dir, &[]);
    assert_refused(&outcome, "is a folder, not an FMU file (an FMU is a zip archive)");
}

#[test]
fn a_full_disk_is_a_clear_error_naming_the_file() {
    let out = cosim_command()
        .args(["simulate", &misbehaving(), "-o", "/dev/full"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("cosim: error: /dev/full: cannot write (No space left on device (os error 28))"),
        "{stderr}"
    );
}

/// Above the FMU's binary (unpacked under the same limit), below the CSV of 1,000,000 rows.
const FILE_SIZE_LIMIT: u64 = 2_000_000;

#[test]
fn a_file_size_limit_keeps_only_complete_rows() {
    let dir = scratch("fsize");
    let csv = dir.join("out.csv");
    let mut command = cosim_command();
    command
        .args(["simulate", &misbehaving(), "--stop", "10000", "--step", "0.01", "-o"])
        .arg(&csv);
    limit_file_size(&mut command, FILE_SIZE_LIMIT);
    let out = command.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("out.csv: cannot write (File too large (os error 27))"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        !text.is_empty() && text.len() as u64 <= FILE_SIZE_LIMIT && text.ends_with('\n'),
        "{} bytes",
        text.len()
    );
    assert!(text.lines().skip(1).all(|l| l.split(',').count() == 2), "{text}");
    let rows = text.lines().count() - 1;
    assert!(
        stderr.contains(&format!("the file keeps the {rows} complete rows written before")),
        "{stderr}"
    );
}

/// 64 MiB, the cap on a model description and on an SSD (system_description::read).
const XML_CAP: usize = 64 << 20;

#[test]
fn a_model_description_above_its_cap_is_refused_before_it_is_inflated() {
    let mut size = 0;
    let (_dir, fmu) = variant("big-description", |entries| {
        assert_eq!(entries[0].0, "modelDescription.xml");
        entries[0].1.resize(XML_CAP + 1, b' ');
        size = entries[0].1.len();
    });
    assert_refused(
        &simulate("big-description", &fmu, &[]),
        &format!(
            "cannot read modelDescription.xml ({size} bytes, more than the 67108864 bytes allowed for a modelDescription.xml)"
        ),
    );
}

#[test]
fn an_ssd_above_its_cap_is_refused_before_it_is_inflated() {
    let dir = scratch("big-ssd-file");
    let ssp = dir.join("big.ssp");
    write_zip(&ssp, &[("SystemStructure.ssd", &vec![b' '; XML_CAP + 1])]);
    let outcome = cosim_in_fresh_tmpdir("big-ssd", &["run", ssp.to_str().unwrap()]);
    assert_refused(
        &outcome,
        &format!(
            "{}!SystemStructure.ssd: {} bytes, more than the 67108864 bytes allowed for a SystemStructure.ssd",
            ssp.display(),
            XML_CAP + 1
        ),
    );
}

#[test]
fn an_absolute_entry_is_refused_not_moved_inside() {
    let (_dir, fmu) = variant("absolute", |entries| entries.push(("/x".into(), b"x".to_vec())));
    assert_refused(
        &simulate("absolute", &fmu, &[]),
        "entry '/x' would be written outside the FMU's folder",
    );
}

#[test]
fn a_disk_that_refuses_the_unpacked_fmu_is_not_blamed_on_the_fmu() {
    let dir = scratch("unpack-disk");
    let mut command = cosim_command();
    command
        .args(["simulate", &misbehaving(), "-o"])
        .arg(dir.join("out.csv"))
        .env("COSIM_FMU_CACHE", dir.join("cache"))
        .env("TMPDIR", &dir);
    limit_file_size(&mut command, 4096);
    let out = command.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "cosim: error: {}: cannot unpack the FMU: cannot write 'binaries/linux64/Misbehaving.so' (File too large (os error 27))",
            misbehaving()
        )),
        "a full cache disk falls back to a temporary folder, and that one's failure names the disk: {stderr}"
    );
    assert!(!stderr.contains("not a valid FMU"), "{stderr}");
}

#[test]
fn an_output_that_would_overwrite_an_input_is_refused() {
    let dir = scratch("overwrite");
    let system = dir.join("s.json");
    std::fs::write(
        &system,
        format!(
            r#"{{"fmus": [{{"path": "{}", "name": "m"}}], "stop_time": 1, "step_size": 0.1}}"#,
            misbehaving()
        ),
    )
    .unwrap();
    let out = cosim_command()
        .arg("run")
        .arg(&system)
        .arg("-o")
        .arg(&system)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim_end(),
        format!(
            "cosim: error: {}: the output would overwrite the input {} (choose another output)",
            system.display(),
            system.display()
        )
    );
    assert!(
        std::fs::read_to_string(&system).unwrap().contains("\"fmus\""),
        "the system is untouched"
    );
    let csv = dir.join("run.csv");
    std::fs::write(&csv, "time\n0\n").unwrap();
    let out = cosim_command()
        .arg("view")
        .arg(&csv)
        .arg("-o")
        .arg(&csv)
        .output()
        .unwrap();
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim_end(),
        format!(
            "cosim: error: {}: the output would overwrite the input {} (choose another output)",
            csv.display(),
            csv.display()
        )
    );
}

#[test]
fn a_message_quoting_a_hostile_name_stays_one_line() {
    let outcome = simulate(
        "hostile-name",
        Path::new(&misbehaving()),
        &["--param", "mode\ncosim: error: forged \u{1b}[31mred=1"],
    );
    assert_eq!(outcome.stderr.lines().count(), 1, "{}", outcome.stderr);
    assert!(!outcome.stderr.contains('\u{1b}'), "{}", outcome.stderr);
    assert_refused(&outcome, "'mode\\ncosim: error: forged \\u{1b}[31mred'");
}

/// A binary whose version or types platform is not its model description's (FMI 2.0: 2.x
/// and "default"; FMI 3.0: 3.x) is not the FMU described: refused right after
/// instantiation, naming what it reports.
#[test]
fn a_binary_that_reports_another_version_or_platform_is_refused_naming_it() {
    for (name, fmu, from, to, reported) in [
        (
            "version-2",
            misbehaving(),
            c"2.0",
            c"1.0",
            r#"fmi2GetVersion "1.0" and fmi2GetTypesPlatform "default" (expected 2.x and default)"#,
        ),
        (
            "platform",
            misbehaving(),
            c"default",
            c"typical",
            r#"fmi2GetVersion "2.0" and fmi2GetTypesPlatform "typical" (expected 2.x and default)"#,
        ),
        (
            "version-3",
            fmu("fmi3/test/Gain.fmu"),
            c"3.0",
            c"9.0",
            r#"fmi3GetVersion "9.0" (expected 3.x)"#,
        ),
    ] {
        let (_dir, variant) = variant_of(&fmu, name, |entries| replace_in_binary(entries, from, to));
        let outcome = simulate(name, &variant, &["--stop", "0.1"]);
        assert_refused(&outcome, &format!(": the binary reports {reported}"));
    }
}
