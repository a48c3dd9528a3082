//! TEMPORARY profiling counters (not to be committed).
use std::sync::Mutex;
use std::time::Duration;
static T: Mutex<Vec<(&'static str, Duration, u64)>> = Mutex::new(Vec::new());
pub(crate) struct Guard(&'static str, std::time::Instant);
pub(crate) fn t(name: &'static str) -> Guard {
    Guard(name, std::time::Instant::now())
}
impl Drop for Guard {
    fn drop(&mut self) {
        let d = self.1.elapsed();
        let mut v = T.lock().unwrap();
        if let Some(e) = v.iter_mut().find(|e| e.0 == self.0) {
            e.1 += d;
            e.2 += 1;
        } else {
            v.push((self.0, d, 1));
        }
    }
}
pub fn dump() {
    let mut v = T.lock().unwrap();
    for (n, d, c) in v.iter() {
        eprintln!("{n:<30} {:>9.3} ms  x{c}", d.as_secs_f64() * 1e3);
    }
    v.clear();
}
