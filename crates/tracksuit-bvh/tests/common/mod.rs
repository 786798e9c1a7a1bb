//! What the BVH test files share.

use tracksuit_bvh::{Bvh, BvhError, ParseErrorKind};

/// A small, valid file: root with 6 channels, one child with 3, an End Site, 2 frames.
pub const SMALL: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 10 20 30 4 5 6
-1 -2 -3 -10 -20 -30 -4 -5 -6
";

/// The line, kind and message of a parse error; panics on any other outcome, showing `input`.
pub fn parse_error_parts(
    result: Result<Bvh, BvhError>,
    input: &str,
) -> (usize, ParseErrorKind, String) {
    match result {
        Err(error @ BvhError::Parse { .. }) => {
            let message = error.to_string();
            let BvhError::Parse { line, kind, .. } = error else {
                unreachable!()
            };
            (line, kind, message)
        }
        Err(other) => panic!("unexpected error kind: {other}"),
        Ok(_) => panic!("parsed invalid text:\n{input}"),
    }
}
