//! Where a run came from, for summary.json: the binary (version, commit, compiler), the
//! machine (CPU, architecture, the vector path used, threads) and the command line.

/// The CPU's model name as the OS reports it (Linux: /proc/cpuinfo), else the architecture.
fn cpu_model() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |key: &str| {
        info.lines()
            .find(|l| l.split(':').next().is_some_and(|k| k.trim() == key))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
            .filter(|v| !v.is_empty())
    };
    // x86-64 names the model; aarch64 kernels give the implementer and part numbers.
    field("model name")
        .or_else(|| {
            let (i, p) = (field("CPU implementer")?, field("CPU part")?);
            Some(format!("implementer {i}, part {p}"))
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

/// summary.json's "provenance".
pub fn provenance(kernels: &str) -> serde_json::Value {
    serde_json::json!({
        "kaen_version": env!("CARGO_PKG_VERSION"),
        "git_commit": crate::GIT_COMMIT,
        "rustc": env!("KAEN_RUSTC"),
        "profile": if cfg!(debug_assertions) { "debug" } else { "release" },
        "cpu": cpu_model(),
        "arch": std::env::consts::ARCH,
        "os": std::env::consts::OS,
        "kernels": kernels,
        "threads": rayon::current_num_threads(),
        "command_line": std::env::args().collect::<Vec<_>>(),
    })
}
