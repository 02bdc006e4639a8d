//! Stable harness of the cargo-fuzz targets in `fuzz/` (which need nightly and run outside CI):
//! the same target bodies (`fuzz/fuzz_targets/readers.rs`) on seeded mutations of the shipped
//! TOML files and of a CSV table — truncations, inserted random bytes, flipped bytes — so the
//! targets keep compiling and every reader is exercised on every test run. A panic fails.

include!("../fuzz/fuzz_targets/readers.rs");

use hydrorotor::rng::Xoshiro256;

fn corpus() -> Vec<Vec<u8>> {
    let ex = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut v: Vec<Vec<u8>> = std::fs::read_dir(&ex)
        .unwrap()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "toml"))
        .map(|e| std::fs::read(e.path()).unwrap())
        .collect();
    v.sort();
    v.push(b"t_s,x_m,p_pa\n0,0,0\n0.001,1e-6,1e5\n0.002,-2e-6,\"3\"\n# c\n0.003,1e308,nan\n".to_vec());
    v
}

fn mutate(src: &[u8], rng: &mut Xoshiro256) -> Vec<u8> {
    let mut b = src.to_vec();
    for _ in 0..1 + rng.next_u64() % 4 {
        let n = b.len().max(1) as u64;
        match rng.next_u64() % 4 {
            0 => b.truncate((rng.next_u64() % n) as usize),
            1 => {
                let at = (rng.next_u64() % n) as usize;
                if at < b.len() {
                    b[at] = rng.next_u64() as u8;
                }
            }
            2 => {
                let at = ((rng.next_u64() % n) as usize).min(b.len());
                let junk = [
                    b"nan".as_slice(),
                    b"1e308",
                    b"-1",
                    b"\r",
                    b"\"",
                    b"[[",
                    b"=",
                    b"\xff\xfe",
                ];
                b.splice(
                    at..at,
                    junk[(rng.next_u64() % junk.len() as u64) as usize]
                        .iter()
                        .copied(),
                );
            }
            _ => {
                let at = ((rng.next_u64() % n) as usize).min(b.len());
                let end = (at + (rng.next_u64() % 64) as usize).min(b.len());
                b.drain(at..end);
            }
        }
    }
    b
}

#[test]
fn toml_and_csv_readers_never_panic_on_mutated_inputs() {
    let corpus = corpus();
    let mut rng = Xoshiro256::seed_from_u64(14);
    let mut n = 0;
    for round in 0..400 {
        for src in &corpus {
            let data = if round == 0 {
                src.clone()
            } else {
                mutate(src, &mut rng)
            };
            toml_readers(&data);
            csv_reader(&data);
            n += 1;
        }
    }
    assert!(n >= 2000, "{n} inputs");
}
