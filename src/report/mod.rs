//! Reports: the JSON documents, tables and pictures the tool writes.

pub mod check;
pub(crate) mod frames;
pub mod grasps;
pub mod plan;
pub mod replay;
pub mod robot;
pub mod robot_check;
pub mod ros;
pub mod schedule;
pub mod sequence;
pub mod svg;

/// Longest output file name kumitate writes, bytes: the file system allows
/// 255, and [`crate::output::write_atomically`]'s temporary name is shorter.
const MAX_FILE_NAME: usize = 200;

/// The name of an output file `<stem>.<extension>` that always fits: a stem
/// too long (a part name may be any length) is cut and given a hash of the
/// whole stem, so that different long names stay different files.
pub fn file_name(stem: &str, extension: &str) -> String {
    let whole = format!("{stem}.{extension}");
    if whole.len() <= MAX_FILE_NAME {
        return whole;
    }
    // Names are ASCII (scene validation), so any byte is a char boundary.
    let keep = MAX_FILE_NAME - extension.len() - 18;
    format!("{}-{:016x}.{extension}", &stem[..keep.min(stem.len())], crate::random::fnv1a(stem.as_bytes()))
}

