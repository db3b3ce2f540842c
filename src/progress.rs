//! The one progress-bar style of the command-line tools: shown on a terminal only, so logs of
//! batch jobs stay clean.

use std::io::IsTerminal;

/// A bar of `total` steps labelled `what` ("rendering", "evaluating"...), or a hidden one when
/// `enabled` is false or stderr is not a terminal.
pub fn bar(total: u64, what: &str, enabled: bool) -> indicatif::ProgressBar {
    if !(enabled && std::io::stderr().is_terminal()) {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(total);
    b.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{what} [{{bar:40}}] {{pos}}/{{len}}, {{elapsed_precise}} (eta {{eta}})"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    b
}
