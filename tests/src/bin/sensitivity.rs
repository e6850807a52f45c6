//! Runs the sensitivity study of the claims that rest on the lost Tables 1–2 and prints its
//! REPRODUCTION.md section: `cargo run --release -p iqv-tests --bin sensitivity [-- COUNT]`
//! (COUNT kept sets per arm, default `sensitivity_report::COUNT`). With the default count it also
//! says whether the numbers the claims cite (`sensitivity_report::CITED`) are current.

use iqv_tests::sensitivity_report::{check_cited, full, run, section, summarize, COUNT, SEARCH};

fn main() -> Result<(), String> {
    let count = match std::env::args().nth(1) {
        Some(a) => a
            .parse()
            .map_err(|e| format!("COUNT must be a number of samples: {a}: {e}"))?,
        None => COUNT,
    };
    if count == COUNT {
        let (studies, summaries) = full()?;
        print!("{}", section(&studies, &summaries));
        check_cited(&summaries)?;
        eprintln!("the claims' cited numbers are current");
    } else {
        let studies = run(count)?;
        let summaries: Vec<_> = studies
            .iter()
            .flat_map(|s| summarize(s, Some(SEARCH)))
            .collect();
        print!("{}", section(&studies, &summaries));
    }
    Ok(())
}
