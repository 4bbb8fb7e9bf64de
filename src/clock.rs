//! Seconds since the Stage started, on every platform: std's Instant on
//! desktop (monotonic), miniquad's date on the web, where Instant panics.

#[derive(Clone, Copy, Debug)]
pub struct Clock {
    #[cfg(not(target_arch = "wasm32"))]
    epoch: std::time::Instant,
    #[cfg(target_arch = "wasm32")]
    epoch: f64,
}

impl Clock {
    pub fn start() -> Clock {
        Clock {
            #[cfg(not(target_arch = "wasm32"))]
            epoch: std::time::Instant::now(),
            #[cfg(target_arch = "wasm32")]
            epoch: miniquad::date::now(),
        }
    }

    /// Seconds since `start()`.
    pub fn now_s(&self) -> f64 {
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.epoch.elapsed().as_secs_f64()
        }
        #[cfg(target_arch = "wasm32")]
        {
            miniquad::date::now() - self.epoch
        }
    }
}
