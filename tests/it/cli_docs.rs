//! docs/cli.md is the command line's reference, generated from the clap definitions of
//! `sphstab::cli::Cli` by `clap-markdown`. This test regenerates it and fails when the committed
//! file differs, so the reference cannot go stale. With `SPHSTAB_UPDATE_DOCS=1` it rewrites the
//! file instead:
//!
//! ```sh
//! SPHSTAB_UPDATE_DOCS=1 cargo test --release --test it cli_docs
//! ```

use std::path::Path;

use sphstab::cli::Cli;

/// The reference as generated from the clap definitions: a title, then one section per
/// subcommand (its usage, its full `--help` text and every flag), no table of contents' footer.
fn generated() -> String {
    let options = clap_markdown::MarkdownOptions::new()
        .title("The `sphstab` command line".to_string())
        .show_footer(false);
    let body = clap_markdown::help_markdown_custom::<Cli>(&options);
    format!(
        "<!-- Generated from the clap definitions (src/cli/) by tests/it/cli_docs.rs; do not edit.\n     \
         Refresh: SPHSTAB_UPDATE_DOCS=1 cargo test --release --test it cli_docs -->\n\n{body}"
    )
}

#[test]
fn docs_cli_md_is_the_reference_generated_from_the_clap_definitions() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cli.md");
    let want = generated();
    if std::env::var_os("SPHSTAB_UPDATE_DOCS").is_some_and(|v| v == "1") {
        std::fs::write(&path, &want).expect("docs/cli.md must be writable");
        return;
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    if have != want {
        let line = have
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| have.lines().count().min(want.lines().count()))
            + 1;
        panic!(
            "docs/cli.md is not the reference generated from the clap definitions (first \
             difference at line {line}); refresh it with\n  \
             SPHSTAB_UPDATE_DOCS=1 cargo test --release --test it cli_docs\nand commit it"
        );
    }
}

#[test]
fn the_generated_reference_names_every_subcommand() {
    // A negative control on the generator: every subcommand of the parser has its section, so
    // an empty or truncated generation cannot pass as up to date.
    use clap::CommandFactory;
    let text = generated();
    let command = Cli::command();
    let names: Vec<&str> = command.get_subcommands().map(|c| c.get_name()).collect();
    assert!(names.len() >= 10, "the CLI has its subcommands: {names:?}");
    for name in names {
        assert!(
            text.contains(&format!("## `sphstab {name}`")),
            "docs/cli.md's generator has no section for `sphstab {name}`"
        );
    }
}
