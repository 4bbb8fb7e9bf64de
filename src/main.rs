//! skin-sample: starts things. Parse the options, load the head (so bad
//! input is reported before any window opens), then hand over to the Stage.
//! Loading the built-in head while the window opens was tried and dropped:
//! on 2 cores it slowed the window more than it hid (docs/PERFORMANCE.md).
//! On the web the options come from the page URL's query (see [`web`]).

use miniquad::conf::WebGLVersion;
use skin_sample::app::cli::{self, Command, Options};
#[cfg(not(target_arch = "wasm32"))]
use skin_sample::assets::export;
use skin_sample::assets::load;
use skin_sample::gpu::gl::context;
use skin_sample::gpu::stage::Stage;
use skin_sample::tools::startup;
#[cfg(not(target_arch = "wasm32"))]
use skin_sample::tools::{accuracy, bench, face_fit, plot, soak};
use skin_sample::util::clock::Clock;
use skin_sample::util::phases::Phases;
#[cfg(not(target_arch = "wasm32"))]
use skin_sample::util::png;

#[cfg(not(target_arch = "wasm32"))]
fn fail(msg: &str) -> ! {
    eprintln!("skin-sample: {msg}");
    std::process::exit(1);
}

/// The web has no process to exit: the message goes to the console and the
/// page, and the module stops (a trap) so nothing half-built runs on.
#[cfg(target_arch = "wasm32")]
fn fail(msg: &str) -> ! {
    web::error(&format!("skin-sample: {msg}"));
    std::process::abort();
}

/// A command-line mistake: exit status 2, as the usage text says.
#[cfg(not(target_arch = "wasm32"))]
fn usage_error(msg: &str) -> ! {
    eprintln!("skin-sample: {msg}");
    std::process::exit(2);
}

#[cfg(target_arch = "wasm32")]
fn usage_error(msg: &str) -> ! {
    fail(msg)
}

/// Where the head's files come from: the disk.
#[cfg(not(target_arch = "wasm32"))]
fn files() -> skin_sample::assets::import::files::Disk {
    skin_sample::assets::import::files::Disk
}

/// ... or the files the page fetched or was given (web/skin_web.js).
#[cfg(target_arch = "wasm32")]
fn files() -> web::PageFiles {
    web::PageFiles
}

/// A loader's note: stderr, or the browser's console.
fn note(line: &str) {
    #[cfg(not(target_arch = "wasm32"))]
    eprintln!("note: {line}");
    #[cfg(target_arch = "wasm32")]
    web::note(&format!("note: {line}"));
}

/// The arguments, and the WebGL version (used on the web only).
#[cfg(not(target_arch = "wasm32"))]
fn arguments() -> (Vec<String>, WebGLVersion) {
    (std::env::args().skip(1).collect(), WebGLVersion::default())
}

#[cfg(target_arch = "wasm32")]
fn arguments() -> (Vec<String>, WebGLVersion) {
    web::arguments(&web::query())
}

fn main() {
    let clock = Clock::start();
    let mut phases = Phases::new(clock);
    let (mut args, webgl_version) = arguments();
    #[cfg(not(target_arch = "wasm32"))]
    if args.first().map(String::as_str) == Some("startup") {
        return startup::command::main(args.split_off(1)).unwrap_or_else(|e| fail(&e));
    }
    let report_startup = startup::take_report_flag(&mut args);
    let opts: Options = match cli::parse(args) {
        Ok(Command::Run(o)) => *o,
        Ok(Command::Help) => {
            print!("{}", cli::USAGE);
            return;
        }
        #[cfg(not(target_arch = "wasm32"))]
        Ok(Command::Accuracy(args)) => return accuracy::main(args).unwrap_or_else(|e| fail(&e)),
        #[cfg(not(target_arch = "wasm32"))]
        Ok(Command::Bench(args)) => return bench::main(args).unwrap_or_else(|e| fail(&e)),
        #[cfg(not(target_arch = "wasm32"))]
        Ok(Command::Soak(args)) => return soak::main(args).unwrap_or_else(|e| fail(&e)),
        #[cfg(not(target_arch = "wasm32"))]
        Ok(Command::PlotProfile(args)) => return plot::main(args).unwrap_or_else(|e| fail(&e)),
        #[cfg(not(target_arch = "wasm32"))]
        Ok(Command::FaceFit(args)) => return face_fit::main(args).unwrap_or_else(|e| fail(&e)),
        #[cfg(target_arch = "wasm32")]
        Ok(_) => fail("accuracy, bench, soak, plot-profile and face-fit run on the desktop only"),
        Err(e) => usage_error(&e),
    };
    #[cfg(not(target_arch = "wasm32"))]
    if let Some(p) = &opts.screenshot {
        if let Err(e) = png::check_target(p) {
            fail(&e);
        }
    }
    #[cfg(not(target_arch = "wasm32"))]
    if let Some(dir) = &opts.write_head {
        if let Err(e) = export::check_target(dir) {
            fail(&e);
        }
    }
    #[cfg(target_arch = "wasm32")]
    if let Err(e) = web::check_options(&opts) {
        usage_error(&e);
    }
    phases.mark("arguments");
    let head = load::head_from(&opts.files, &files(), &mut phases).unwrap_or_else(|e| fail(&e));
    for line in &head.notes {
        note(line);
    }
    #[cfg(not(target_arch = "wasm32"))]
    if let Some(path) = &opts.write_layers {
        return head.write_layer_sheet(path).unwrap_or_else(|e| fail(&e));
    }
    #[cfg(not(target_arch = "wasm32"))]
    if let Some(dir) = &opts.write_head {
        let files = export::write_head(dir, &head.mesh).unwrap_or_else(|e| fail(&e));
        println!(
            "wrote {} files into {}; to view them as the built-in head:\n  {}",
            files.len(),
            dir.display(),
            export::load_command(&dir.display().to_string())
        );
        return;
    }
    let title = "Skin sample: Maj's real-time skin shader";
    let mut conf = context::window_conf(title, (opts.width, opts.height), opts.vsync as i32);
    conf.platform.webgl_version = webgl_version;
    // Frames that need no work are not drawn (src/gpu/stage.rs): the loop
    // waits for events unless the Stage asks for an update. A `--frames` run
    // draws every frame and needs no asking.
    conf.platform.blocking_event_loop = opts.frames.is_none();
    phases.mark("window configuration");
    miniquad::start(conf, move || {
        // miniquad calls this once the window and its GL context exist.
        phases.mark("window and GL context (miniquad)");
        let stage = Stage::new(head, &opts, clock).unwrap_or_else(|e| fail(&e));
        phases.mark("Stage::new: shaders, textures, buffers");
        // The first frame's end is the summary's `startup_ms`, on the same
        // clock: `skin-sample startup` subtracts `ready_ms` from it.
        if report_startup {
            eprintln!("{}{}", startup::REPORT_PREFIX, phases.json());
        }
        Box::new(stage.with_alloc_counter(counting::allocations))
    });
}

/// The web side: options from the page URL's query, messages to the page.
/// The JavaScript half is web/skin_web.js. Plain string work is tested on
/// the desktop too.
#[cfg(any(target_arch = "wasm32", test))]
mod web {
    use std::path::{Path, PathBuf};

    use miniquad::conf::WebGLVersion;
    use skin_sample::app::cli::Options;
    use skin_sample::assets::import::files::{self, Entry, Files};

    /// Query keys that are options without a value (`?still` or `?still=1`).
    const FLAGS: [&str; 7] = [
        "still",
        "hold-light",
        "no-hud",
        "vsync",
        "hdr",
        "no-translucency",
        "exact",
    ];
    /// The web-only option: `--webgl 1|2` (`?webgl=1`) forces a WebGL
    /// version; without it the page takes WebGL2 where the browser has it.
    const WEBGL_OPTION: &str = "--webgl";

    /// `?frames=30&still=1&size=320x180` as the command line
    /// `--frames 30 --still --size 320x180`, so src/app/cli.rs parses both.
    pub fn query_arguments(query: &str) -> Vec<String> {
        let mut args = Vec::new();
        for pair in query.trim_start_matches('?').split('&') {
            if pair.is_empty() {
                continue;
            }
            let (key, value) = pair.split_once('=').unwrap_or((pair, ""));
            let (key, value) = (percent_decode(key), percent_decode(value));
            if FLAGS.contains(&key.as_str()) {
                if value != "0" {
                    args.push(format!("--{key}"));
                }
            } else {
                args.push(format!("--{key}"));
                args.push(value);
            }
        }
        args
    }

    /// URL query decoding: `+` is a space, `%XX` a byte; a broken escape
    /// stays as written (the option parser then names it).
    fn percent_decode(s: &str) -> String {
        let b = s.as_bytes();
        let mut out = Vec::with_capacity(b.len());
        let mut i = 0;
        while i < b.len() {
            let hex = |c: u8| (c as char).to_digit(16);
            match b[i] {
                b'+' => out.push(b' '),
                b'%' if i + 2 < b.len() => match (hex(b[i + 1]), hex(b[i + 2])) {
                    (Some(h), Some(l)) => {
                        out.push((h * 16 + l) as u8);
                        i += 2;
                    }
                    _ => out.push(b'%'),
                },
                c => out.push(c),
            }
            i += 1;
        }
        String::from_utf8_lossy(&out).into_owned()
    }

    /// The query as arguments for src/app/cli.rs, less the web-only `--webgl`,
    /// and the WebGL version: the one asked for, else WebGL2 where the
    /// browser has it (GLSL 300 es), else WebGL1 (GLSL 100).
    pub fn arguments(query: &str) -> (Vec<String>, WebGLVersion) {
        let mut args = Vec::new();
        let mut forced = None;
        let mut it = query_arguments(query).into_iter();
        while let Some(a) = it.next() {
            if a == WEBGL_OPTION {
                forced = it.next();
            } else {
                args.push(a);
            }
        }
        let version = match forced.as_deref() {
            Some("1") => WebGLVersion::WebGL1,
            Some("2") => WebGLVersion::WebGL2,
            Some(v) => {
                // Reported like any option mistake, before a context exists.
                args = vec![format!("--webgl={v}: expected 1 or 2")];
                WebGLVersion::WebGL1
            }
            None if has_webgl2() => WebGLVersion::WebGL2,
            None => WebGLVersion::WebGL1,
        };
        (args, version)
    }

    /// What the web build cannot do: write files.
    pub fn check_options(o: &Options) -> Result<(), String> {
        if o.screenshot.is_some() {
            return Err("--screenshot: desktop only (on the web, screenshot the canvas)".into());
        }
        if o.write_layers.is_some() {
            return Err("--write-layers: desktop only (the page writes no files)".into());
        }
        if o.write_head.is_some() {
            return Err("--write-head: desktop only (the page writes no files)".into());
        }
        Ok(())
    }

    /// The files web/skin_web.js holds: those it fetched before the wasm
    /// started (`?head=` and what it names, the texture options) or was
    /// given by a drop, under the paths the query names them by. Read
    /// through imports, on demand; paths are compared after
    /// [`files::lexical`], as the page does.
    pub struct PageFiles;

    /// What `skin_web_file_size` answers for a file the page does not hold.
    const NOT_HELD: f64 = -1.0;
    /// ... for a fetch that failed without an HTTP status (network error).
    const FETCH_FAILED: f64 = -2.0;

    impl PageFiles {
        fn key(path: &Path) -> String {
            files::lexical(path).to_string_lossy().into_owned()
        }

        /// Bytes of the file, or the page's answer for one it lacks (see
        /// [`NOT_HELD`]; below -99: minus the HTTP status the server gave).
        fn size(path: &Path) -> Result<u64, f64> {
            let size = page_file_size(&Self::key(path));
            if size >= 0.0 {
                Ok(size as u64)
            } else {
                Err(size)
            }
        }
    }

    impl Files for PageFiles {
        fn entry(&self, path: &Path) -> Result<Entry, String> {
            match Self::size(path) {
                Ok(size) => Ok(Entry::File(size)),
                Err(answer) if answer == NOT_HELD => Err("cannot open: not among the files \
                                                          the page fetched or was given"
                    .into()),
                Err(answer) if answer == FETCH_FAILED => Err("cannot open: the page could \
                                                              not fetch it (network error)"
                    .into()),
                Err(status) => Err(format!("cannot open: the server answered HTTP {}", -status)),
            }
        }

        fn read(&self, path: &Path) -> Result<Vec<u8>, String> {
            let size = Self::size(path)
                .map_err(|_| "cannot read: the page no longer holds it".to_owned())?;
            Ok(page_file_read(&Self::key(path), size as usize))
        }

        fn list(&self, dir: &Path) -> Vec<PathBuf> {
            let dir = files::lexical(dir);
            page_file_names()
                .lines()
                .map(PathBuf::from)
                .filter(|p| p.parent().unwrap_or(Path::new("")) == dir)
                .collect()
        }
    }

    /// The version of web/skin_web.js this build expects: miniquad's
    /// plugin loader compares the two and logs an error when they differ.
    #[cfg(target_arch = "wasm32")]
    #[no_mangle]
    pub extern "C" fn skin_web_crate_version() -> u32 {
        2
    }

    #[cfg(target_arch = "wasm32")]
    extern "C" {
        fn skin_web_query_len() -> usize;
        fn skin_web_query_write(dst: *mut u8, len: usize);
        fn skin_web_has_webgl2() -> bool;
        fn skin_web_error(msg: *const u8, len: usize);
        fn skin_web_note(msg: *const u8, len: usize);
        fn skin_web_file_size(name: *const u8, name_len: usize) -> f64;
        fn skin_web_file_read(name: *const u8, name_len: usize, dst: *mut u8, len: usize);
        fn skin_web_file_names_len() -> usize;
        fn skin_web_file_names_write(dst: *mut u8, len: usize);
    }

    #[cfg(target_arch = "wasm32")]
    fn page_file_size(key: &str) -> f64 {
        // SAFETY: the import only reads the name's bytes.
        unsafe { skin_web_file_size(key.as_ptr(), key.len()) }
    }

    #[cfg(target_arch = "wasm32")]
    fn page_file_read(key: &str, size: usize) -> Vec<u8> {
        let mut buf = vec![0u8; size];
        // SAFETY: the import writes at most `size` bytes into the buffer.
        unsafe { skin_web_file_read(key.as_ptr(), key.len(), buf.as_mut_ptr(), size) };
        buf
    }

    /// The held files' paths, one a line.
    #[cfg(target_arch = "wasm32")]
    fn page_file_names() -> String {
        // SAFETY: the import writes exactly `len` bytes into the buffer.
        unsafe {
            let len = skin_web_file_names_len();
            let mut buf = vec![0u8; len];
            skin_web_file_names_write(buf.as_mut_ptr(), len);
            String::from_utf8_lossy(&buf).into_owned()
        }
    }

    /// The desktop tests: a page that holds no files.
    #[cfg(not(target_arch = "wasm32"))]
    fn page_file_size(_: &str) -> f64 {
        NOT_HELD
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn page_file_read(_: &str, _: usize) -> Vec<u8> {
        Vec::new()
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn page_file_names() -> String {
        String::new()
    }

    /// console.log.
    #[cfg(target_arch = "wasm32")]
    pub fn note(msg: &str) {
        // SAFETY: the import copies the bytes before returning.
        unsafe { skin_web_note(msg.as_ptr(), msg.len()) }
    }

    /// The page URL's query string (`location.search`).
    #[cfg(target_arch = "wasm32")]
    pub fn query() -> String {
        // SAFETY: the import writes exactly `len` bytes into the buffer.
        unsafe {
            let len = skin_web_query_len();
            let mut buf = vec![0u8; len];
            skin_web_query_write(buf.as_mut_ptr(), len);
            String::from_utf8_lossy(&buf).into_owned()
        }
    }

    #[cfg(target_arch = "wasm32")]
    fn has_webgl2() -> bool {
        // SAFETY: a plain query into web/skin_web.js.
        unsafe { skin_web_has_webgl2() }
    }

    /// The desktop tests: as a browser without WebGL2.
    #[cfg(not(target_arch = "wasm32"))]
    fn has_webgl2() -> bool {
        false
    }

    /// console.error and a line on the page.
    #[cfg(target_arch = "wasm32")]
    pub fn error(msg: &str) {
        // SAFETY: the import copies the bytes before returning.
        unsafe { skin_web_error(msg.as_ptr(), msg.len()) }
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        fn strings(v: &[&str]) -> Vec<String> {
            v.iter().map(|s| s.to_string()).collect()
        }

        #[test]
        fn query_becomes_the_command_line() {
            let q = "?frames=30&still=1&camera=0.45,0.1,560&light=0.8%2C0.5%2C450\
                     &size=320x180&model=paper&no-hud&vsync=0&webgl=1";
            assert_eq!(
                query_arguments(q),
                strings(&[
                    "--frames",
                    "30",
                    "--still",
                    "--camera",
                    "0.45,0.1,560",
                    "--light",
                    "0.8,0.5,450",
                    "--size",
                    "320x180",
                    "--model",
                    "paper",
                    "--no-hud",
                    "--webgl",
                    "1"
                ])
            );
            let (rest, version) = arguments(q);
            assert!(matches!(version, WebGLVersion::WebGL1));
            assert!(!rest.iter().any(|a| a.contains("webgl")));
            assert!(skin_sample::app::cli::parse(rest).is_ok());
            assert!(matches!(arguments("?webgl=2").1, WebGLVersion::WebGL2));
            // Without a choice: WebGL2 where the browser has it (here: not).
            assert!(matches!(arguments("").1, WebGLVersion::WebGL1));
            let bad = skin_sample::app::cli::parse(arguments("?webgl=3").0).unwrap_err();
            assert!(bad.contains("--webgl=3"), "{bad}");
        }

        #[test]
        fn writing_files_is_refused_and_reading_them_is_not() {
            for q in ["?write-layers=a.png", "?frames=1&screenshot=a.png"] {
                let Ok(skin_sample::app::cli::Command::Run(o)) =
                    skin_sample::app::cli::parse(arguments(q).0)
                else {
                    panic!("{q}: not a run");
                };
                assert!(check_options(&o).is_err(), "{q}");
            }
            assert!(check_options(&Options::default()).is_ok());
            let Ok(skin_sample::app::cli::Command::Run(o)) = skin_sample::app::cli::parse(
                arguments("?head=heads/a.glb&albedo=heads/a.png&units=cm").0,
            ) else {
                panic!("?head=: not a run");
            };
            assert!(check_options(&o).is_ok());
            let e = PageFiles.entry(Path::new("heads/a.glb")).unwrap_err();
            assert!(e.contains("not among the files the page"), "{e}");
        }

        #[test]
        fn odd_queries_reach_the_parser_as_written() {
            assert!(query_arguments("").is_empty());
            assert!(query_arguments("?").is_empty());
            assert_eq!(query_arguments("?model=a%2"), strings(&["--model", "a%2"]));
            assert_eq!(
                query_arguments("?model=%zz+x"),
                strings(&["--model", "%zz x"])
            );
            // A value-taking key without a value: the parser names it.
            let e = skin_sample::app::cli::parse(query_arguments("?frames")).unwrap_err();
            assert!(e.contains("--frames"), "{e}");
        }
    }
}

/// A counting global allocator (docs/PERFORMANCE.md): the `--frames` summary reports the
/// heap allocations of its steady-state frames (`steady_allocs`), which
/// tests/alloc.rs holds at zero. One relaxed atomic add per allocation.
mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::sync::atomic::{AtomicU64, Ordering};

    pub struct Counting;

    static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

    // SAFETY: forwards every call to the system allocator unchanged.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
            System.alloc(layout)
        }
        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
            System.alloc_zeroed(layout)
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
            System.realloc(ptr, layout, new_size)
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            System.dealloc(ptr, layout)
        }
    }

    #[global_allocator]
    static GLOBAL: Counting = Counting;

    /// Allocations (and reallocations) since the process started.
    pub fn allocations() -> u64 {
        ALLOCATIONS.load(Ordering::Relaxed)
    }
}
