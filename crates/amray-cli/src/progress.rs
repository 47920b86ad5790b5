//! Progress bars for long work (indicatif), hidden when stderr is not a terminal so that
//! logs and tests stay clean.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar with a message, position, length and ETA.
pub fn bar(message: &'static str, len: u64) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template(
            "{msg:>10} [{bar:40}] {pos}/{len} {elapsed_precise} ETA {eta}",
        )
        .expect("the template is valid")
        .progress_chars("=> "),
    );
    bar.set_message(message);
    // Redrawn on a timer, so that the elapsed time moves during work that reports
    // progress rarely (a GPU frame is one dispatch).
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    bar
}

/// A render progress callback `(done, total)` in tiles that drives `bar`.
pub fn tiles(bar: &ProgressBar) -> impl Fn(u64, u64) + Sync + '_ {
    move |done, total| {
        bar.set_length(total);
        bar.set_position(done);
    }
}
