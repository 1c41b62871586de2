//! Logging policy and the [`Context`] handed to models.
//!
//! Policy: messages with status fmi2Discard, fmi2Error or fmi2Fatal are always reported (as the
//! Reference FMUs do for errors: the importer must learn why a call failed even with logging
//! off). Every other message is reported only when its category is enabled. Categories are the
//! model's plus [`crate::description::LAYER_LOG_CATEGORIES`]; `loggingOn` at instantiation or
//! `fmi2SetDebugLogging` with no category list switches all of them, `logAll` too.

use std::borrow::Cow;

use crate::description::ModelDescription;
use crate::types::Status;

/// Where messages go: `(status, category, message)`, the message not yet escaped for printf.
pub(crate) type Sink = Box<dyn Fn(Status, &str, &str)>;

/// Doubles every `%` so that a logger that treats the message as a printf format (as the
/// standard's variadic signature invites) prints it verbatim.
pub fn escape_percent(message: &str) -> Cow<'_, str> {
    if message.contains('%') { Cow::Owned(message.replace('%', "%%")) } else { Cow::Borrowed(message) }
}

/// The category the layer uses for its own messages of a status.
pub(crate) fn status_category(status: Status) -> &'static str {
    match status {
        Status::Ok | Status::Warning | Status::Pending => "logStatusWarning",
        Status::Discard => "logStatusDiscard",
        Status::Error => "logStatusError",
        Status::Fatal => "logStatusFatal",
    }
}

/// The enabled categories and the sink of one instance.
pub(crate) struct Logger {
    sink: Option<Sink>,
    categories: Vec<&'static str>,
    enabled: Vec<bool>,
}

impl Logger {
    pub(crate) fn new(desc: &ModelDescription, sink: Option<Sink>, logging_on: bool) -> Logger {
        let categories: Vec<&'static str> = desc.all_log_categories().map(|c| c.name).collect();
        Logger { sink, enabled: vec![logging_on; categories.len()], categories }
    }

    /// A logger that reports nothing.
    #[cfg(test)]
    pub(crate) fn silent() -> Logger {
        Logger { sink: None, categories: Vec::new(), enabled: Vec::new() }
    }

    pub(crate) fn is_enabled(&self, category: &str) -> bool {
        match self.categories.iter().position(|c| *c == category) {
            Some(i) => self.enabled[i],
            // A category the description does not list: only with everything enabled.
            None => self.all_enabled(),
        }
    }

    fn all_enabled(&self) -> bool {
        !self.enabled.is_empty() && self.enabled.iter().all(|e| *e)
    }

    pub(crate) fn would_report(&self, status: Status, category: &str) -> bool {
        self.sink.is_some() && (status >= Status::Discard || self.is_enabled(category))
    }

    pub(crate) fn emit(&self, status: Status, category: &str, message: &str) {
        if self.would_report(status, category)
            && let Some(sink) = &self.sink
        {
            sink(status, category, message);
        }
    }

    /// `fmi2SetDebugLogging`: with no categories, switches all; otherwise switches the listed
    /// ones (`logAll` means all). Unknown names are returned and nothing changes.
    pub(crate) fn set_debug_logging(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        if let Some(bad) = names.iter().find(|n| !self.categories.iter().any(|c| c == *n)) {
            return Err((*bad).to_owned());
        }
        if names.is_empty() || names.contains(&"logAll") {
            self.enabled.iter_mut().for_each(|e| *e = on);
        }
        for n in names {
            if let Some(i) = self.categories.iter().position(|c| c == n) {
                self.enabled[i] = on;
            }
        }
        Ok(())
    }

    #[cfg(test)]
    pub(crate) fn enabled_categories(&self) -> Vec<&'static str> {
        self.categories.iter().zip(&self.enabled).filter(|(_, e)| **e).map(|(c, _)| *c).collect()
    }
}

/// The path of a `file:` URI (see [`Context::resource_dir`]); `None` for another scheme, a
/// remote host or a malformed %-escape.
pub fn file_uri_path(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let path = if let Some(r) = rest.strip_prefix("//") {
        // An authority: empty or localhost.
        let slash = r.find('/')?;
        let host = &r[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        &r[slash..]
    } else {
        rest
    };
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k] == b'%' {
            let hex = std::str::from_utf8(bytes.get(k + 1..k + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            k += 3;
        } else {
            out.push(bytes[k]);
            k += 1;
        }
    }
    let mut text = String::from_utf8(out).ok()?;
    // A drive letter: /C:/x is C:/x.
    let b = text.as_bytes();
    if b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        text.remove(0);
    }
    Some(std::path::PathBuf::from(text))
}

/// What a model sees of its instance while the layer calls it: the instance name, the current
/// time, the resource location, and the logger.
pub struct Context<'a> {
    logger: Option<&'a Logger>,
    instance_name: &'a str,
    resource_location: Option<&'a str>,
    time: f64,
    warned: bool,
}

impl<'a> Context<'a> {
    pub(crate) fn new(
        logger: &'a Logger,
        instance_name: &'a str,
        resource_location: Option<&'a str>,
        time: f64,
    ) -> Self {
        Context { logger: Some(logger), instance_name, resource_location, time, warned: false }
    }

    /// A context that reports nothing, for testing a model without the FMI layer.
    pub fn detached(instance_name: &'a str, time: f64) -> Self {
        Context { logger: None, instance_name, resource_location: None, time, warned: false }
    }

    /// The instance name given to `fmi2Instantiate`.
    pub fn instance_name(&self) -> &str {
        self.instance_name
    }

    /// The `fmuResourceLocation` URI given to `fmi2Instantiate`, if any.
    pub fn resource_location(&self) -> Option<&str> {
        self.resource_location
    }

    /// The folder of `fmuResourceLocation` as a path, if it is a `file:` URI (`file:///a/b`,
    /// `file://localhost/a/b`, `file:/a/b`; %-escapes decoded; `file:///C:/x` is `C:/x`).
    pub fn resource_dir(&self) -> Option<std::path::PathBuf> {
        self.resource_location.and_then(file_uri_path)
    }

    /// The current time: the start time during initialization, the current communication point
    /// during a step.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Whether a message of this category would be reported (to skip formatting costly debug
    /// output).
    pub fn is_enabled(&self, category: &str) -> bool {
        self.logger.is_some_and(|l| l.would_report(Status::Ok, category))
    }

    /// Logs a message. fmi2Discard/Error/Fatal messages are always reported; others only if the
    /// category is enabled. Logging a warning makes the current FMI call return fmi2Warning
    /// (unless it fails anyway).
    pub fn log(&mut self, category: &str, status: Status, message: &str) {
        if status == Status::Warning {
            self.warned = true;
        }
        if let Some(l) = self.logger {
            l.emit(status, category, message);
        }
    }

    pub(crate) fn warned(&self) -> bool {
        self.warned
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::{LogCategory, ModelDescription};
    use std::cell::RefCell;
    use std::rc::Rc;

    static D: ModelDescription = ModelDescription::new("L", "L", &[])
        .log_categories(&[LogCategory::new("logModel", "m"), LogCategory::new("logSolver", "s")]);

    type Seen = Rc<RefCell<Vec<(Status, String, String)>>>;

    fn logger(on: bool) -> (Logger, Seen) {
        let seen: Seen = Rc::default();
        let s2 = Rc::clone(&seen);
        let sink: Sink = Box::new(move |st, c, m| s2.borrow_mut().push((st, c.into(), m.into())));
        (Logger::new(&D, Some(sink), on), seen)
    }

    #[test]
    fn escape() {
        assert_eq!(escape_percent("100% of %s"), "100%% of %%s");
        assert!(matches!(escape_percent("plain"), Cow::Borrowed(_)));
    }

    #[test]
    fn errors_are_always_reported_debug_only_when_enabled() {
        let (l, seen) = logger(false);
        l.emit(Status::Ok, "logModel", "debug");
        l.emit(Status::Warning, "logStatusWarning", "warn");
        l.emit(Status::Discard, "logStatusDiscard", "discard");
        l.emit(Status::Error, "logStatusError", "error");
        l.emit(Status::Fatal, "logStatusFatal", "fatal");
        let msgs: Vec<String> = seen.borrow().iter().map(|x| x.2.clone()).collect();
        assert_eq!(msgs, ["discard", "error", "fatal"]);

        let (l, seen) = logger(true);
        l.emit(Status::Ok, "logModel", "debug");
        l.emit(Status::Warning, "logStatusWarning", "warn");
        assert_eq!(seen.borrow().len(), 2);
    }

    #[test]
    fn set_debug_logging() {
        let (mut l, seen) = logger(false);
        assert!(l.enabled_categories().is_empty());
        l.set_debug_logging(true, &["logSolver"]).unwrap();
        assert_eq!(l.enabled_categories(), ["logSolver"]);
        l.emit(Status::Ok, "logModel", "no");
        l.emit(Status::Ok, "logSolver", "yes");
        assert_eq!(seen.borrow().len(), 1);
        assert_eq!(l.set_debug_logging(true, &["logSolver", "nope"]), Err("nope".into()));
        assert_eq!(l.enabled_categories(), ["logSolver"], "a failed call changes nothing");
        l.set_debug_logging(true, &[]).unwrap();
        assert_eq!(l.enabled_categories().len(), 7);
        assert!(l.is_enabled("unlisted"), "everything on enables unlisted categories");
        l.set_debug_logging(false, &["logAll"]).unwrap();
        assert!(l.enabled_categories().is_empty());
        assert!(!l.is_enabled("unlisted"));
        l.set_debug_logging(true, &["logAll"]).unwrap();
        l.set_debug_logging(false, &["logModel"]).unwrap();
        assert!(!l.is_enabled("logModel") && l.is_enabled("logSolver"));
    }

    #[test]
    fn file_uris_become_paths() {
        use std::path::PathBuf;
        let p = |s: &str| file_uri_path(s);
        assert_eq!(p("file:///tmp/a%20b/resources"), Some(PathBuf::from("/tmp/a b/resources")));
        assert_eq!(p("file://localhost/tmp/r/"), Some(PathBuf::from("/tmp/r/")));
        assert_eq!(p("file:/tmp/r"), Some(PathBuf::from("/tmp/r")));
        assert_eq!(p("file:///C:/fmu/resources"), Some(PathBuf::from("C:/fmu/resources")));
        assert_eq!(p("file://server/share"), None);
        assert_eq!(p("http://x/y"), None);
        assert_eq!(p("file:///bad%2"), None);
        assert_eq!(p("file:///bad%zz"), None);
    }

    #[test]
    fn context_logs_and_tracks_warnings() {
        let (l, seen) = logger(false);
        let mut ctx = Context::new(&l, "inst", Some("file:///r"), 1.5);
        assert_eq!((ctx.instance_name(), ctx.time(), ctx.resource_location()), ("inst", 1.5, Some("file:///r")));
        assert!(!ctx.is_enabled("logModel"));
        ctx.log("logModel", Status::Ok, "hidden");
        assert!(!ctx.warned());
        ctx.log("logModel", Status::Warning, "hidden warning");
        assert!(ctx.warned());
        ctx.log("logModel", Status::Error, "shown");
        assert_eq!(seen.borrow().len(), 1);
        assert_eq!(seen.borrow()[0], (Status::Error, "logModel".into(), "shown".into()));
        let mut d = Context::detached("x", 0.0);
        d.log("logModel", Status::Fatal, "nowhere");
        assert!(!d.is_enabled("logModel"));
        assert!(!Logger::silent().would_report(Status::Fatal, "x"));
    }
}
