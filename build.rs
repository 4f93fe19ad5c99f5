//! Puts the commit the binary was built from into `RUPTURE_COMMIT` (for `--version` and
//! `rupture info`): the short hash of HEAD, or "unknown" when git or the repository is not
//! there (a source tarball). Uncommitted changes are not flagged: that would rebuild the crate
//! at every edit.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

fn main() {
    let commit = git(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=RUPTURE_COMMIT={commit}");
    // Rebuild when HEAD moves (a commit, a checkout) or the ref it names changes.
    for path in [
        git(&["rev-parse", "--git-path", "HEAD"]),
        git(&["rev-parse", "--symbolic-full-name", "HEAD"])
            .and_then(|r| git(&["rev-parse", "--git-path", &r])),
    ]
    .into_iter()
    .flatten()
    // A missing path (a packed ref) would rerun this script at every build.
    .filter(|p| std::path::Path::new(p).exists())
    {
        println!("cargo:rerun-if-changed={path}");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
