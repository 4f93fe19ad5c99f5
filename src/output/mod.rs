//! Output: VTK XML frames with a `.pvd` collection, CSV time series, PNG plots.
//!
//! Every file is written atomically (temp file + rename, see [`atomic`]), so a killed run
//! never leaves a truncated frame, index or series behind.

pub mod atomic;
pub mod csv;
pub mod fit;
pub mod glyphs;
pub mod image;
pub mod plot;
pub mod pvd;
pub mod vtk;

pub use atomic::{remove_stale_temp_files, write_atomic, write_atomic_with};
pub use csv::{CsvSeries, RowLengthError, column_name, read_csv};
pub use plot::{PlotSpec, Series, SeriesStyle, plot_png};
pub use pvd::{PvdCollection, PvdEntry};
pub use vtk::{Field, FieldData, PointCloud, polydata_xml, write_polydata};
