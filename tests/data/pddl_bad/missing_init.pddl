; Malformed problem: no :init section.
(define (problem bad_case)
(:domain cpfleet_surface_auvs)
(:objects
    wp0 wp1 - waypoint
    ob1 - observation_point
    r1 - rexrov
    cam1 - sensors
)
(:goal (and
    (rexrov_image_observed wp1 ob1)
))
)
