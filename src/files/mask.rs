//! Flat masks of the file calls (grade, keymix): a channel of a flat file read whole and held
//! to the deep image it weights, before any work: the channel must be there, the mask must be
//! of the image's frame (the same display window) and cover the image's data window.

use super::monitor::Reporter;
use crate::error::{Error, Result};
use crate::exr::{read_flat, read_flat_header, PartHeader};
use crate::flat::FlatImage;
use crate::window::Window;
use std::path::Path;

/// The mask `path`'s flat image, checked against the deep part `against` (of the file named
/// `input`) for the call `what`: refused when it lacks `channel`, when its display window is
/// not the image's, or when its data window does not hold `data` (the image's data window,
/// or the union of the windows of a call's inputs).
pub(crate) fn read_mask(
    path: &Path,
    channel: &str,
    against: &PartHeader,
    data: Window,
    what: &str,
    report: &mut Reporter,
) -> Result<FlatImage> {
    let name = path.display();
    report.stage(&format!("reading the mask {name}"))?;
    let header = read_flat_header(path)?;
    let has = header.channels.iter().any(|c| c.name == channel);
    if !has {
        let names: Vec<&str> = header.channels.iter().map(|c| c.name.as_str()).collect();
        return Err(Error::invalid_argument(format!(
            "{what}: the mask {name} has no channel {channel} (it has {})",
            names.join(", ")
        )));
    }
    let (d, m) = (against.display_window, header.display_window);
    if d != m {
        return Err(Error::invalid_argument(format!(
            "{what}: the mask {name} is of a {} x {} frame (display window {}), the image of a \
             {} x {} frame ({}): a mask must be of the image's frame",
            m.width(),
            m.height(),
            bounds(m),
            d.width(),
            d.height(),
            bounds(d)
        )));
    }
    let w = header.data_window;
    let holds = w.x_min <= data.x_min
        && w.y_min <= data.y_min
        && w.x_max >= data.x_max
        && w.y_max >= data.y_max;
    if !holds {
        return Err(Error::invalid_argument(format!(
            "{what}: the mask {name}'s data window {} does not cover the image's {}",
            bounds(w),
            bounds(data)
        )));
    }
    read_flat(path)
}

/// `x_min,y_min,x_max,y_max`.
fn bounds(w: Window) -> String {
    format!("{},{},{},{}", w.x_min, w.y_min, w.x_max, w.y_max)
}
