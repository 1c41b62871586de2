//! Unpacking an `.fmu` (a zip archive) as a simulator does: its files into a directory, and from
//! `modelDescription.xml` the GUID and the model identifier that names the binary.

use std::fmt::Display;
use std::fs::File;
use std::path::{Path, PathBuf};

/// An FMU archive unpacked into a directory.
#[derive(Clone, Debug)]
pub struct Unpacked {
    /// The directory: the FMU's root.
    pub dir: PathBuf,
    /// The text of `modelDescription.xml`.
    pub model_description: String,
    /// Its `guid`.
    pub guid: String,
    /// Its Co-Simulation `modelIdentifier`.
    pub model_identifier: String,
    /// The binary for this platform: `binaries/<platform>/<modelIdentifier>.<extension>`.
    pub library: PathBuf,
}

/// The FMI 2.0 platform folder and the shared-library extension of this (64-bit) target.
const PLATFORM: (&str, &str) = if cfg!(target_os = "windows") {
    ("win64", "dll")
} else if cfg!(target_os = "macos") {
    ("darwin64", "dylib")
} else {
    ("linux64", "so")
};

/// Unpacks `archive` into `dir`, which is removed first if it exists (so a library already
/// loaded from it stays mapped, unlinked rather than overwritten): one directory per caller.
pub fn unpack(archive: &Path, dir: &Path) -> Result<Unpacked, String> {
    let at = |e: &dyn Display| format!("{}: {e}", archive.display());
    let file = File::open(archive).map_err(|e| at(&e))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| at(&e))?;
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    zip.extract(dir).map_err(|e| at(&e))?;
    let model_description = std::fs::read_to_string(dir.join("modelDescription.xml")).map_err(|e| at(&e))?;
    let guid = attribute(&model_description, "fmiModelDescription", "guid")
        .ok_or_else(|| at(&"modelDescription.xml has no guid"))?;
    let model_identifier = attribute(&model_description, "CoSimulation", "modelIdentifier")
        .ok_or_else(|| at(&"modelDescription.xml has no CoSimulation modelIdentifier"))?;
    let (platform, extension) = PLATFORM;
    let library = dir.join("binaries").join(platform).join(format!("{model_identifier}.{extension}"));
    if !library.is_file() {
        return Err(at(&format!("no binary binaries/{platform}/{model_identifier}.{extension}")));
    }
    Ok(Unpacked { dir: dir.to_path_buf(), model_description, guid, model_identifier, library })
}

/// The value of the attribute `name` of the first `<element ...>` in `xml`, as written (GUIDs
/// and identifiers need no entity decoding).
fn attribute(xml: &str, element: &str, name: &str) -> Option<String> {
    let open = format!("<{element}");
    let start = xml
        .match_indices(&open)
        .map(|(k, _)| k + open.len())
        .find(|&k| xml[k..].starts_with(|c: char| c.is_whitespace() || c == '>' || c == '/'))?;
    let tag = &xml[start..start + xml[start..].find('>')?];
    let key = format!("{name}=\"");
    let value_at =
        tag.match_indices(&key).map(|(k, _)| k).find(|&k| tag[..k].ends_with(char::is_whitespace))? + key.len();
    let value = &tag[value_at..];
    Some(value[..value.find('"')?].to_owned())
}

#[cfg(test)]
mod tests {
    use super::attribute;

    #[test]
    fn attributes_of_the_first_matching_element() {
        let xml = "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\"\n  xguid=\"no\"\tguid=\"{1-2}\">\
                   <CoSimulationX modelIdentifier=\"no\"/><CoSimulation modelIdentifier=\"Ring\" canGetAndSetFMUstate=\"true\"/>";
        assert_eq!(attribute(xml, "fmiModelDescription", "guid").as_deref(), Some("{1-2}"));
        assert_eq!(attribute(xml, "CoSimulation", "modelIdentifier").as_deref(), Some("Ring"));
        assert_eq!(attribute(xml, "CoSimulation", "needsExecutionTool"), None);
        assert_eq!(attribute(xml, "ModelExchange", "modelIdentifier"), None);
    }
}
