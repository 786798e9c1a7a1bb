//! Shared by the integration tests: the synthetic animation as an [`Animation`].

use tracksuit_export::Animation;
use tracksuit_testkit::synthetic;

/// [`synthetic::walking_poses`] as an animation.
pub fn synthetic_animation() -> Animation {
    let (skeleton, poses) = synthetic::walking_poses();
    Animation::from_poses(skeleton, synthetic::FPS, &poses).expect("synthetic poses are valid")
}
