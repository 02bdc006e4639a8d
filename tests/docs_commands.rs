//! Every shell block of README.md and docs/*.md runs as written.
//!
//! A block fenced ```` ```sh ```` (or `bash`, `shell`) is run command by command (lines joined at a
//! trailing `\`, comments and blank lines skipped) with `sh -c`, in a fresh temporary folder per
//! page holding a copy of `examples/`, with the built `hydrorotor` binary first on `PATH`. The
//! blocks of one page run in order and share that folder, so a page may make a file in one command
//! (`system design --out gain.toml`) and use it in the next. `cargo run --release --` is replaced
//! by the binary; `cargo test …` (this suite itself) is not run.
//!
//! A block that cannot run here (it needs PyPI, runs `cargo bench`, the comparison script) is
//! fenced ```` ```sh no-run ````. Any other tag is an error, so a typo cannot skip a block, and an
//! unlabelled fence whose lines start with `hydrorotor` or `cargo` is an error too. The test fails
//! with `file:line`, the command and its stderr for every command that exits non-zero, and checks
//! that every untagged shell block ran.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const SHELL_LANGS: [&str; 3] = ["sh", "bash", "shell"];

/// One command of a block: the 1-based line it starts on and its text (continuations joined).
struct Cmd {
    line: usize,
    text: String,
}

/// One fenced shell block.
struct Block {
    line: usize,
    run: bool,
    commands: Vec<Cmd>,
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The pages: README.md and every docs/*.md, sorted.
fn pages() -> Vec<PathBuf> {
    let mut v = vec![repo().join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(repo().join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    v.extend(docs);
    v
}

/// Parse the shell blocks of a Markdown page; errors (unknown tag, unlabelled command block)
/// are returned as `file:line: message`.
fn shell_blocks(name: &str, text: &str) -> Result<Vec<Block>, String> {
    let mut blocks = Vec::new();
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i].trim_start();
        let Some(info) = l.strip_prefix("```") else {
            i += 1;
            continue;
        };
        let start = i + 1; // 1-based line of the fence
        let mut words = info.split_whitespace();
        let lang = words.next().unwrap_or("");
        let tags: Vec<&str> = words.collect();
        let mut body = Vec::new();
        i += 1;
        while i < lines.len() && !lines[i].trim_start().starts_with("```") {
            body.push((i + 1, lines[i]));
            i += 1;
        }
        if i == lines.len() {
            return Err(format!("{name}:{start}: code fence never closed"));
        }
        i += 1; // closing fence
        if lang.is_empty() {
            if let Some((n, _)) = body.iter().find(|(_, b)| {
                let b = b.trim_start();
                b.starts_with("hydrorotor ") || b.starts_with("cargo ")
            }) {
                return Err(format!(
                    "{name}:{n}: a command in an unlabelled code block; fence it ```sh (or ```sh no-run)"
                ));
            }
            continue;
        }
        if !SHELL_LANGS.contains(&lang) {
            continue;
        }
        if let Some(t) = tags.iter().find(|t| **t != "no-run") {
            return Err(format!(
                "{name}:{start}: unknown tag `{t}` on a shell block (only `no-run`)"
            ));
        }
        let mut commands: Vec<Cmd> = Vec::new();
        let mut pending: Option<Cmd> = None;
        for (n, raw) in body {
            let t = raw.trim_end();
            let (piece, more) = match t.strip_suffix('\\') {
                Some(p) => (p, true),
                None => (t, false),
            };
            match pending.as_mut() {
                Some(c) => {
                    c.text.push(' ');
                    c.text.push_str(piece.trim());
                }
                None => {
                    let s = piece.trim();
                    if s.is_empty() || s.starts_with('#') {
                        continue;
                    }
                    pending = Some(Cmd {
                        line: n,
                        text: s.to_string(),
                    });
                }
            }
            if !more {
                commands.extend(pending.take());
            }
        }
        commands.extend(pending.take());
        blocks.push(Block {
            line: start,
            run: tags.is_empty(),
            commands,
        });
    }
    Ok(blocks)
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// What running one page gave: blocks run, commands run, failures (`file:line: …`).
struct PageRun {
    blocks_run: usize,
    commands_run: usize,
    failures: Vec<String>,
}

fn run_page(name: &str, blocks: &[Block]) -> PageRun {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_hydrorotor"));
    let bin_dir = bin.parent().expect("binary folder").to_path_buf();
    let path = match std::env::var_os("PATH") {
        Some(p) => {
            let mut v = vec![bin_dir];
            v.extend(std::env::split_paths(&p));
            std::env::join_paths(v).unwrap()
        }
        None => bin_dir.into_os_string(),
    };
    let dir = std::env::temp_dir().join(format!(
        "hydrorotor-docs-{}-{}",
        std::process::id(),
        name.replace(['/', '.'], "_")
    ));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&repo().join("examples"), &dir.join("examples"));
    let mut out = PageRun {
        blocks_run: 0,
        commands_run: 0,
        failures: Vec::new(),
    };
    'blocks: for b in blocks.iter().filter(|b| b.run) {
        for c in &b.commands {
            let text = match c.text.strip_prefix("cargo run --release --") {
                Some(rest) => format!("hydrorotor{rest}"),
                None => c.text.clone(),
            };
            if text.starts_with("cargo test") {
                continue; // this suite itself
            }
            if text.starts_with("cargo ") {
                out.failures.push(format!(
                    "{name}:{}: `{text}` cannot run in the test; fence the block ```sh no-run",
                    c.line
                ));
                break 'blocks;
            }
            let t0 = Instant::now();
            let r = Command::new("sh")
                .arg("-c")
                .arg(&text)
                .current_dir(&dir)
                .env("PATH", &path)
                .output();
            out.commands_run += 1;
            let fail = match r {
                Err(e) => Some(format!("could not start sh: {e}")),
                Ok(o) if !o.status.success() => Some(format!(
                    "exit {}\n  stderr: {}",
                    o.status.code().map_or("by signal".to_string(), |c| c.to_string()),
                    String::from_utf8_lossy(&o.stderr)
                        .trim()
                        .replace('\n', "\n          ")
                )),
                Ok(_) => None,
            };
            if let Some(f) = fail {
                out.failures
                    .push(format!("{name}:{}: `{text}` failed: {f}", c.line));
                // Later commands of the page may need this one's output.
                break 'blocks;
            }
            let dt = t0.elapsed().as_secs_f64();
            if dt > 5.0 {
                eprintln!("{name}:{}: slow ({dt:.1} s): {text}", c.line);
            }
        }
        out.blocks_run += 1;
    }
    if out.failures.is_empty() {
        let _ = std::fs::remove_dir_all(&dir);
    } else {
        eprintln!("{name}: files left in {}", dir.display());
    }
    out
}

#[test]
fn every_shell_block_of_readme_and_docs_runs_as_written() {
    let t0 = Instant::now();
    let mut parsed = Vec::new();
    let mut errors = Vec::new();
    for p in pages() {
        let name = p.strip_prefix(repo()).unwrap().display().to_string();
        let text = std::fs::read_to_string(&p).unwrap();
        match shell_blocks(&name, &text) {
            Ok(b) => parsed.push((name, b)),
            Err(e) => errors.push(e),
        }
    }
    let runs: Vec<(String, usize, PageRun)> = std::thread::scope(|s| {
        let handles: Vec<_> = parsed
            .iter()
            .map(|(name, blocks)| {
                let expected = blocks.iter().filter(|b| b.run).count();
                s.spawn(move || (name.clone(), expected, run_page(name, blocks)))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let (mut blocks, mut commands, mut skipped) = (0, 0, 0);
    for (name, expected, r) in &runs {
        errors.extend(r.failures.iter().cloned());
        if r.failures.is_empty() && r.blocks_run != *expected {
            errors.push(format!("{name}: {} of {expected} shell blocks ran", r.blocks_run));
        }
        blocks += r.blocks_run;
        commands += r.commands_run;
    }
    for (name, b) in &parsed {
        for blk in b.iter().filter(|b| !b.run) {
            skipped += 1;
            eprintln!("{name}:{}: block tagged no-run, not run", blk.line);
        }
    }
    eprintln!(
        "{} pages, {blocks} shell blocks ({commands} commands) run, {skipped} tagged no-run, {:.1} s",
        runs.len(),
        t0.elapsed().as_secs_f64()
    );
    assert!(
        errors.is_empty(),
        "documented commands fail as written:\n{}",
        errors.join("\n")
    );
    assert!(
        blocks >= 2,
        "only {blocks} shell blocks found in README.md and docs/"
    );
}

#[test]
fn the_block_parser_joins_continuations_and_refuses_unknown_tags() {
    let md = "x\n```sh\nhydrorotor a \\\n    --b 1   # note\n\n# comment\nhydrorotor c\n```\n```sh no-run\ncargo bench\n```\n";
    let b = shell_blocks("t.md", md).unwrap();
    assert_eq!(b.len(), 2);
    assert!(b[0].run && !b[1].run);
    assert_eq!(b[0].commands.len(), 2);
    assert_eq!(b[0].commands[0].line, 3);
    assert_eq!(b[0].commands[0].text, "hydrorotor a --b 1   # note");
    assert_eq!(b[0].commands[1].line, 7);
    let e = shell_blocks("t.md", "```sh norun\nhydrorotor x\n```\n")
        .err()
        .unwrap();
    assert!(e.starts_with("t.md:1: unknown tag `norun`"), "{e}");
    let e = shell_blocks("t.md", "\n```\nhydrorotor x\n```\n").err().unwrap();
    assert!(e.starts_with("t.md:3: a command in an unlabelled"), "{e}");
    let e = shell_blocks("t.md", "```sh\nhydrorotor x\n").err().unwrap();
    assert!(e.contains("never closed"), "{e}");
}
