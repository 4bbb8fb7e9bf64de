//! skin-sample: starts things. Parse the options, load the head (so bad
//! input is reported before any window opens), then hand over to the Stage.

use skin_sample::cli::{self, Command, Options};
use skin_sample::clock::Clock;
use skin_sample::gpu::stage::Stage;
use skin_sample::{accuracy, bench, load, screenshot, soak};

fn fail(msg: &str) -> ! {
    eprintln!("skin-sample: {msg}");
    std::process::exit(1);
}

fn main() {
    let clock = Clock::start();
    let opts: Options = match cli::parse(std::env::args().skip(1)) {
        Ok(Command::Run(o)) => o,
        Ok(Command::Help) => {
            print!("{}", cli::USAGE);
            return;
        }
        Ok(Command::Accuracy(args)) => return accuracy::main(args).unwrap_or_else(|e| fail(&e)),
        Ok(Command::Bench(args)) => return bench::main(args).unwrap_or_else(|e| fail(&e)),
        Ok(Command::Soak(args)) => return soak::main(args).unwrap_or_else(|e| fail(&e)),
        Err(e) => {
            eprintln!("skin-sample: {e}");
            std::process::exit(2);
        }
    };
    if let Some(p) = &opts.screenshot {
        if let Err(e) = screenshot::check_target(p) {
            fail(&e);
        }
    }
    let head = load::head(&opts).unwrap_or_else(|e| fail(&e));
    for note in &head.notes {
        eprintln!("note: {note}");
    }
    let conf = miniquad::conf::Conf {
        window_title: "Skin sample: Maj's real-time skin shader".to_string(),
        window_width: opts.width as i32,
        window_height: opts.height as i32,
        high_dpi: false,
        platform: miniquad::conf::Platform {
            swap_interval: Some(if opts.vsync { 1 } else { 0 }),
            ..Default::default()
        },
        ..Default::default()
    };
    miniquad::start(conf, move || match Stage::new(head, &opts, clock) {
        Ok(stage) => Box::new(stage),
        Err(e) => fail(&e),
    });
}
