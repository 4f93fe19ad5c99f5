//! The repository documents itself: every relative link of the Markdown files and every
//! page under docs/ that a source file, test or scene names exists, and no file points outside the
//! repository.

use std::path::{Path, PathBuf};

use super::common;

/// Pages other pathways add next to these; linked from docs/README.md before they land.
const PENDING_PAGES: [&str; 2] = ["grid.md", "lbm_dem.md"];

/// Text files of the repository that a user reads: sources, tests, scenes, scripts, docs.
fn text_files() -> Vec<PathBuf> {
    let root = common::root();
    let mut out = vec![root.join("README.md"), root.join("Cargo.toml")];
    let mut stack: Vec<PathBuf> = ["src", "tests", "inputs", "docs", "benches", "scripts"]
        .iter()
        .map(|d| root.join(d))
        .collect();
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p
                .extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| ["rs", "md", "toml", "sh", "py"].contains(&x))
            {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

fn rel(p: &Path) -> String {
    p.strip_prefix(common::root())
        .unwrap_or(p)
        .display()
        .to_string()
}

/// Markdown links `](target)` that are relative file paths (no scheme, no pure anchor).
fn relative_links(text: &str) -> Vec<String> {
    text.split("](")
        .skip(1)
        .filter_map(|rest| rest.split(')').next())
        .map(|t| t.split('#').next().unwrap_or("").to_string())
        .filter(|t| !t.is_empty() && !t.contains("://") && !t.starts_with("mailto:"))
        .collect()
}

#[test]
fn docs_links_resolve() {
    let mut missing = Vec::new();
    for file in text_files()
        .into_iter()
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
    {
        let text = std::fs::read_to_string(&file).unwrap();
        let dir = file.parent().unwrap();
        for link in relative_links(&text) {
            let pending = PENDING_PAGES.iter().any(|p| link.ends_with(p));
            if !dir.join(&link).exists() && !pending {
                missing.push(format!("{}: {link}", rel(&file)));
            }
        }
    }
    assert!(missing.is_empty(), "broken links:\n{}", missing.join("\n"));
}

#[test]
fn docs_pages_named_in_files_exist() {
    let root = common::root();
    let mut missing = Vec::new();
    for file in text_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (i, _) in text.match_indices("docs/") {
            let name: String = text[i..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || "/_.-".contains(*c))
                .collect();
            let name = name.trim_end_matches('.');
            if name.ends_with(".md") && !root.join(name).exists() {
                missing.push(format!("{}: {name}", rel(&file)));
            }
        }
    }
    assert!(missing.is_empty(), "missing pages:\n{}", missing.join("\n"));
}

#[test]
fn nothing_points_outside_the_repository() {
    // Built from pieces so that this file does not match itself.
    let outside = [
        ["DESIGN", ".md"].concat(),
        ["VALIDATION", ".md"].concat(),
        ["seeds", "/"].concat(),
        ["../", "shared"].concat(),
    ];
    let mut hits = Vec::new();
    for file in text_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (n, line) in text.lines().enumerate() {
            if outside.iter().any(|o| line.contains(o.as_str())) {
                hits.push(format!("{}:{}: {line}", rel(&file), n + 1));
            }
        }
    }
    assert!(
        hits.is_empty(),
        "references outside the repository:\n{}",
        hits.join("\n")
    );
}

#[test]
fn licences_match_the_manifest() {
    let root = common::root();
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    assert!(manifest.contains("license = \"MIT OR Apache-2.0\""));
    let mit = std::fs::read_to_string(root.join("LICENSE-MIT")).unwrap();
    assert!(mit.contains("Permission is hereby granted, free of charge"));
    let apache = std::fs::read_to_string(root.join("LICENSE-APACHE")).unwrap();
    assert!(apache.contains("Apache License") && apache.contains("Version 2.0, January 2004"));
}
