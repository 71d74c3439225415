//! What an instance under test logged, and the text a library exports: shared by the FMI
//! 2.0 and the FMI 3.0 callers (both number statuses alike and send NUL-terminated text).

use std::ffi::{CStr, c_char};
use std::sync::Mutex;

/// One message the FMU sent to the logger.
#[derive(Clone, Debug)]
pub struct LogLine {
    pub status: u32,
    pub category: String,
    pub message: String,
}

/// The messages of one instance, in order. Its address is the instance's environment,
/// so it is boxed by its owner and outlives the FMU instance.
#[derive(Default)]
pub struct Log(Mutex<Vec<LogLine>>);

impl Log {
    /// Keeps one message, as the logger callbacks receive it.
    ///
    /// # Safety
    /// `category` and `message` are NULL or NUL-terminated strings.
    pub unsafe fn push(&self, status: u32, category: *const c_char, message: *const c_char) {
        let text = |pointer: *const c_char| {
            if pointer.is_null() {
                String::new()
            } else {
                // SAFETY: the caller's promise.
                unsafe { CStr::from_ptr(pointer) }.to_string_lossy().into_owned()
            }
        };
        self.0.lock().unwrap().push(LogLine {
            status,
            category: text(category),
            message: text(message),
        });
    }

    /// The lines so far, kept.
    pub fn lines(&self) -> Vec<LogLine> {
        self.0.lock().unwrap().clone()
    }

    /// The lines so far, forgotten.
    pub fn take(&self) -> Vec<LogLine> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }

    /// The last message logged, for error assertions.
    pub fn last_message(&self) -> String {
        self.0
            .lock()
            .unwrap()
            .last()
            .map(|l| l.message.clone())
            .unwrap_or_default()
    }
}

/// The signature of `fmi2exportModelDescription` and its FMI 3.0 twin (not part of FMI).
pub type ExportText = unsafe extern "C" fn(*mut u8, usize) -> usize;

/// The text an export function writes (the generated `modelDescription.xml`).
pub fn exported_text(export: ExportText) -> String {
    // SAFETY: a NULL buffer only asks for the size.
    let needed = unsafe { export(std::ptr::null_mut(), 0) };
    let mut buffer = vec![0u8; needed];
    // SAFETY: the buffer has the `needed` bytes.
    unsafe { export(buffer.as_mut_ptr(), needed) };
    buffer.pop();
    String::from_utf8(buffer).expect("UTF-8 model description")
}
