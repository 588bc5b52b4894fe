; Malformed problem: an AUV speed below cpfleet's supported range.
(define (problem bad_case)
(:domain cpfleet_surface_auvs)
(:objects
    wp0 wp1 - waypoint
    ob1 - observation_point
    r1 - rexrov
    cam1 - sensors
)
(:init
    (rexrov_at r1 wp0)
    (rexrov_available r1)
    (rexrov_undocked r1)
    (rexrov_capable r1)
    (rexrov_on_board cam1 r1)
    (rexrov_camera_free cam1)
    (= (rexrov_energy_capacity r1) 100)
    (= (rexrov_consumption_rate r1) 0.1)
    (= (rexrov_recharge_rate r1) 0.2)
    (= (rexrov_avg_forward_speed r1) 0.0000001)  ; <- error: below the slowest supported speed
    (= (rexrov_energy r1) 100)
    (= (rexrov_sample_data r1) 0)
    (= (rexrov_sample_data_capacity r1) 5)
    (= (rexrov_image_data r1) 0)
    (= (rexrov_image_data_capacity r1) 5)
    (control_centre_at wp0)
    (channel_free wp0)
    (observation_at ob1 wp1)
    (= (ob_image_capture ob1) 1)
    (= (distance wp0 wp1) 10)
    (= (distance wp1 wp0) 10)
    (= (circle-perimeter) 50.24)
)
(:goal (and
    (rexrov_image_observed wp1 ob1)
))
)
