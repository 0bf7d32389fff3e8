fn main() {
    std::process::exit(patwin_cli::cli::main());
}
