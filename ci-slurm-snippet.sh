step "the render farm on a real single-node Slurm cluster (tools/farm-slurm-test.sh)"
# Installs and starts Slurm with ../shared/tools/slurm-local.sh, runs the example job
# arrays, byte-compares merged tiles and frames; skipped with a message only where Slurm
# cannot be started. The glint binary is the one `cargo test --workspace` just built.
cargo build --quiet -p glint-cli
timeout 900 bash tools/farm-slurm-test.sh target/debug/glint
