//! The road of the footprint contact (contact = 3) from the FMU's parameters: a built-in shape,
//! or a road file found through `fmuResourceLocation`, sampled into the polyline the contact
//! sees. Read once, when the stationary state is prepared at initialisation; an FMU state
//! carries the road file's profile as it was sampled then, so that neither a step nor a restored
//! state reads a file.

use std::path::{Path, PathBuf};

use fmi2_cs::{Context, ModelError, Store};
use ringtire::contact::RoadCurve;
use ringtire_road::spec::RoadParams;
use ringtire_road::{RoadShape, TabulatedRoad};

use crate::variables::string as st;

/// The file `name` names: itself if absolute, else relative to the FMU's resources folder.
fn resolve(name: &str, ctx: &Context<'_>) -> Result<PathBuf, ModelError> {
    let path = Path::new(name);
    if path.is_absolute() {
        return Ok(path.to_path_buf());
    }
    let dir = ctx.resource_dir().ok_or_else(|| {
        ModelError::error(format!(
            "parameter `roadFile` = `{name}` is relative, but fmuResourceLocation ({}) is not a file: URI of a local \
             folder to take it from: give an absolute path",
            ctx.resource_location().unwrap_or("not given")
        ))
    })?;
    Ok(dir.join(path))
}

/// Reads the road file of road = 7: OpenCRG (`.crg`) averaged over the tyre width `width` (m)
/// about the reference line, or a two-column table.
fn read_file(v: &Store, ctx: &Context<'_>, width: f64) -> ringtire::Result<RoadShape> {
    let name = v.string(st::ROAD_FILE);
    if name.trim().is_empty() {
        return Err(ringtire::Error::Invalid(
            "parameter `roadFile` is empty: road = 7 reads the road from that file (a two-column table or OpenCRG .crg)"
                .into(),
        ));
    }
    let path = resolve(name, ctx).map_err(|e| ringtire::Error::Invalid(e.message().to_string()))?;
    let crg = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("crg"));
    let table = if crg { ringtire_road::crg::read(&path, width, 0.0)? } else { TabulatedRoad::read(&path)? };
    Ok(RoadShape::Tabulated(table))
}

/// The road as a curve for a ring of free radius `radius` and width `width` (m), and a line
/// saying what it is.
pub(crate) fn curve(
    p: &RoadParams,
    v: &Store,
    ctx: &Context<'_>,
    radius: f64,
    width: f64,
) -> Result<(RoadCurve, String), ModelError> {
    let err = |e: ringtire::Error| ModelError::error(e.to_string());
    let shape = p.shape(|| read_file(v, ctx, width)).map_err(err)?;
    let (from, to) = p.range(&shape, radius);
    let curve = shape.curve(from, to, p.step).map_err(err)?;
    let line =
        format!("road: {shape}, sampled over [{from}, {to}] m (roadStep {} m): {} vertices", p.step, curve.s().len());
    Ok((curve, line))
}
