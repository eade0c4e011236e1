//! `[[fuel]]`: a fuel region as the scene declares it (paper §2.3 and §5): its cells (a box,
//! rows of a mask, or a picture), the constants of eq. (14), its start and its path.

use super::mask;
use crate::input::{Check, Exact, Loc, Rect, SceneError, Tab, Val};

crate::section! {
    /// A region of square cells of side `cell` on a grid, kept as a graph (cells and their
    /// 4-neighbour adjacency) so that it can move along a path.
    pub struct FuelRegion<V> {
        pub name: String,
        /// The key of the region's table, and its place, for messages.
        pub key: String,
        #[serde(skip)]
        pub loc: Loc,
        pub cell: V,
        pub fuel: u32,
        pub temp: V,
        pub ignition: V,
        /// The constants of eq. (14) enter only κ, η and σ, computed exactly from them.
        pub c_s: Exact,
        pub h: Exact,
        pub lambda: Exact,
        pub c_v: Exact,
        pub emit: u32,
        pub t0: V,
        pub solid_when_extinguished: bool,
        /// World position of the grid's corner (0, 0) at the start.
        pub origin: (V, V),
        pub nx: u32,
        pub ny: u32,
        /// Grid coordinates (ix, iy) of the cells, iy counted from the bottom, in row order.
        pub cells: Vec<(u32, u32)>,
        /// Cells whose centre lies in the box start at this temperature.
        pub hot: Option<(Rect<V>, V)>,
        /// Keyframes (step, x, y, angle in degrees) of the region's centre and rotation.
        pub path: Vec<(u64, V, V, V)>,
    }
}

/// The most cells a region may have across (and the most a fuel mask's side may have).
pub const MAX_CELLS_ACROSS: u32 = 4096;

impl FuelRegion<Val> {
    /// `[[fuel]]` number `i`.
    pub fn load(t: &Tab, i: usize, dt: &Val) -> Result<Self, SceneError> {
        let cell = t.num("cell", Check::Positive)?;
        let (origin, nx, ny, cells) = shape(t, &cell)?;
        Ok(FuelRegion {
            name: match t.opt_str("name")? {
                Some((n, _)) => n,
                None => format!("fuel{i}"),
            },
            key: t.path().to_string(),
            loc: Loc::of_offset(t.doc().src, t.offset()),
            fuel: t.int("fuel", 0, 1_000_000_000)? as u32,
            temp: t.num_or("temp", "0", Check::NonNegative)?,
            ignition: t.num("ignition", Check::Positive)?,
            c_s: Exact(t.num("C_s", Check::NonNegative)?),
            h: Exact(t.num("h", Check::NonNegative)?),
            lambda: Exact(t.num("lambda", Check::NonNegative)?),
            c_v: Exact(t.num("c_v", Check::Positive)?),
            emit: t.int_or("emit", 1, 0, 10_000)? as u32,
            t0: t.num_or("T0", "1", Check::NonNegative)?,
            solid_when_extinguished: t.bool_or("solid_when_extinguished", false)?,
            cell,
            origin,
            nx,
            ny,
            cells,
            hot: hot(t)?,
            path: path(t, dt)?,
        })
    }
}

/// Grid coordinates (ix, iy) of cells.
type CellList = Vec<(u32, u32)>;
/// A region's origin, its grid's size and its cells.
type Cells = ((Val, Val), u32, u32, CellList);

/// The region's cells: exactly one of a box, `mask` rows, or an `image`.
fn shape(t: &Tab, cell: &Val) -> Result<Cells, SceneError> {
    let given = [t.has("x_min"), t.has("mask"), t.has("image")];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(t.err_here("give exactly one shape: a box (x_min, y_min, x_max, y_max), `mask` rows, or an `image`"));
    }
    if t.has("x_min") {
        return box_cells(t, cell);
    }
    let rows = match t.strs("mask")? {
        Some(rows) => rows,
        None => {
            let (file, at) = t.str("image")?;
            mask::image_rows(t.doc(), &file, at, &t.key("image"))?
        }
    };
    let (nx, ny, cells) = mask_cells(t, &rows)?;
    let origin = (t.num("x", Check::Any)?, t.num("y", Check::Any)?);
    Ok((origin, nx, ny, cells))
}

/// A box of whole cells.
fn box_cells(t: &Tab, cell: &Val) -> Result<Cells, SceneError> {
    let rect = t.rect()?;
    let span = |lo: &Val, hi: &Val| -> Result<u32, SceneError> {
        let n = hi.d.minus(lo.d).div_round(cell.d).unwrap_or(0);
        if !(1..=MAX_CELLS_ACROSS as i128).contains(&n) {
            let msg = format!(
                "the box is {n} cells of {} across: must be 1 to {MAX_CELLS_ACROSS}",
                cell.d
            );
            return Err(t.doc().err_loc(hi.loc, &hi.key, msg));
        }
        Ok(n as u32)
    };
    let nx = span(&rect.x_min, &rect.x_max)?;
    let ny = span(&rect.y_min, &rect.y_max)?;
    let cells = (0..ny).flat_map(|y| (0..nx).map(move |x| (x, y))).collect();
    Ok(((rect.x_min, rect.y_min), nx, ny, cells))
}

/// The cells of mask rows (`#` fuel; `.` or a space empty), the first row at the top.
fn mask_cells(t: &Tab, rows: &[String]) -> Result<(u32, u32, CellList), SceneError> {
    let ny = rows.len() as u32;
    let nx = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0) as u32;
    if ny == 0 || nx == 0 || nx > MAX_CELLS_ACROSS || ny > MAX_CELLS_ACROSS {
        let msg = format!("the shape must have 1 to {MAX_CELLS_ACROSS} rows and columns");
        return Err(t.doc().err_at(t.offset(), &t.key("mask"), msg));
    }
    let mut cells = Vec::new();
    for (r, row) in rows.iter().enumerate().rev() {
        let y = ny - 1 - r as u32;
        for (x, ch) in row.chars().enumerate() {
            match ch {
                '#' => cells.push((x as u32, y)),
                '.' | ' ' => {}
                other => {
                    let msg =
                        format!("unknown mask character `{other}` (`#` fuel, `.` or space empty)");
                    return Err(t.doc().err_at(t.offset(), &t.key("mask"), msg));
                }
            }
        }
    }
    cells.sort_by_key(|&(x, y)| (y, x));
    Ok((nx, ny, cells))
}

/// `hot = {x_min, y_min, x_max, y_max, temp}`: cells that start hot.
fn hot(t: &Tab) -> Result<Option<(Rect<Val>, Val)>, SceneError> {
    match t.table("hot")? {
        Some(h) => Ok(Some((h.rect()?, h.num("temp", Check::NonNegative)?))),
        None => Ok(None),
    }
}

/// `path = [{time, x, y, angle}, ...]`: the region's centre and rotation (degrees).
fn path(t: &Tab, dt: &Val) -> Result<Vec<(u64, Val, Val, Val)>, SceneError> {
    let mut out: Vec<(u64, Val, Val, Val)> = Vec::new();
    for k in t.tables("path")? {
        let step = k.time_step(dt, out.last().map(|l| l.0))?;
        let angle = k.num_or("angle", "0", Check::range("-36000", "36000"))?;
        out.push((
            step,
            k.num("x", Check::Any)?,
            k.num("y", Check::Any)?,
            angle,
        ));
    }
    Ok(out)
}
