"""Decision layer: deciders that propose maneuver plans and turn failures into feedback."""
