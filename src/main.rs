//! `hydrorotor` command-line tool. Argument parsing and file handling only; the physics is in
//! the library. Errors print on one line to stderr; bad input exits with code 2; a result
//! refused under `--strict` (a failed verdict check) exits with code 3.

mod cli;

use clap::Parser;

fn main() {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => {}
        Err(e) => {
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
            let msg = cli::name_flags(msg, &e).replace('\n', " ");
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
