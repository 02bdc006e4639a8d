//! `hydrorotor` command-line tool. Argument parsing and file handling only; the physics is in
//! the library. Errors print on one line to stderr; bad input exits with code 2; a result
//! refused under `--strict` (a failed verdict check) exits with code 3.

mod cli;

use clap::Parser;

fn main() {
    use hydrorotor::io::output;
    let args = match cli::Cli::try_parse() {
        Ok(a) => a,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            // clap's message on one line: the error and its details, without usage and hints.
            let text = e.to_string();
            let lines: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .filter(|l| !l.is_empty())
                .collect();
            eprintln!("{}", one_line(&lines.join(" ")));
            std::process::exit(2);
        }
    };
    // All-or-nothing outputs: every file waits as `.NAME.tmp-PID` until the run has succeeded;
    // an error, a panic, Ctrl-C or SIGTERM removes them and leaves existing files untouched.
    output::defer_renames();
    output::install_signal_cleanup();
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        output::discard();
        default_hook(info);
    }));
    let result = cli::run(args).and_then(|()| output::commit().map_err(anyhow::Error::from));
    match result {
        Ok(()) => cli::common::print_notes(),
        Err(e) => {
            output::discard();
            // The context chain on one line, without repeating a cause that an outer message
            // already quotes (our Io error prints its OS error itself).
            let mut msg = e.to_string();
            for cause in e.chain().skip(1) {
                let c = cause.to_string();
                if !msg.contains(&c) {
                    msg.push_str(": ");
                    msg.push_str(&c);
                }
            }
            let msg = one_line(&cli::name_flags(msg, &e));
            eprintln!("error: {msg}");
            let code = if e.downcast_ref::<cli::common::Refused>().is_some() {
                3
            } else if e.downcast_ref::<hydrorotor::Error>().is_some() {
                2
            } else {
                1
            };
            std::process::exit(code);
        }
    }
}

/// A message on one line and of readable length: control characters (line breaks, `\r`)
/// become spaces, a run of more than 20 digits (a 309-digit number) keeps its first 17 with
/// `…`, a word longer than 200 characters (a quoted binary line) is cut to 160, and the whole
/// message is cut at 600 characters.
fn one_line(msg: &str) -> String {
    const DIGITS_MAX: usize = 20;
    const DIGITS_KEEP: usize = 17;
    const WORD_MAX: usize = 200;
    const WORD_KEEP: usize = 160;
    const TOTAL_MAX: usize = 600;
    let flat: String = msg
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    // Digit runs.
    let mut short = String::with_capacity(flat.len());
    let mut run = 0usize;
    for c in flat.chars() {
        if c.is_ascii_digit() {
            run += 1;
            if run <= DIGITS_KEEP {
                short.push(c);
            } else if run == DIGITS_MAX + 1 {
                short.push('…');
            } else if run <= DIGITS_MAX {
                short.push(c);
            }
        } else {
            if run > DIGITS_MAX {
                // Drop the digits kept beyond DIGITS_KEEP before the ellipsis.
                let ell = short.pop();
                for _ in DIGITS_KEEP..DIGITS_MAX {
                    short.pop();
                }
                short.extend(ell);
            }
            run = 0;
            short.push(c);
        }
    }
    if run > DIGITS_MAX {
        let ell = short.pop();
        for _ in DIGITS_KEEP..DIGITS_MAX {
            short.pop();
        }
        short.extend(ell);
    }
    let mut out = String::with_capacity(short.len().min(TOTAL_MAX + 8));
    for (i, word) in short.split(' ').enumerate() {
        if i > 0 {
            out.push(' ');
        }
        if word.chars().count() > WORD_MAX {
            out.extend(word.chars().take(WORD_KEEP));
            out.push('…');
        } else {
            out.push_str(word);
        }
    }
    if out.chars().count() > TOTAL_MAX {
        out = out.chars().take(TOTAL_MAX).collect::<String>() + " …";
    }
    out
}

#[cfg(test)]
mod tests {
    use super::one_line;

    #[test]
    fn long_numbers_words_and_messages_are_shortened() {
        let big = format!("value {} is too big", "9".repeat(309));
        assert_eq!(one_line(&big), format!("value {}… is too big", "9".repeat(17)));
        assert_eq!(one_line("12345678901234567890 ok"), "12345678901234567890 ok");
        assert_eq!(one_line("a\rb\nc"), "a b c");
        let long = "x".repeat(1000);
        assert_eq!(one_line(&long).chars().count(), 161);
        let many = vec!["1.5"; 100_000].join(", ");
        assert!(one_line(&many).chars().count() <= 602);
    }
}
