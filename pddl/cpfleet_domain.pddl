; cpfleet_domain.pddl: the oil-platform AUV/ASV domain of cpfleet (PDDL2.1, durative actions).
;
; Compatible with the published ICAPS 2019 domain `domain_surface_auvs`: the same
; types, action names, parameter lists (order and types), predicates and
; functions, and the same conditions and effects (but for deviation 6, which only
; rules out actions no valid plan can hold), so that a timed plan valid under one
; domain is valid under the other for problems with the same facts.
;
; Deliberate deviations from the published domain:
;  1. `close_to` is declared as (close_to ?wp ?dock - waypoint): the published
;     declaration repeats the parameter name ?wp, which several PDDL parsers
;     reject.  Its meaning is unchanged: ?dock is the refuelling point that
;     serves an AUV at ?wp.
;  2. The spacing typos `?asv_wamv -robot-surface`, `?rov -rexrov` and
;     `?o -observation_point` are written with a separated dash.
;  3. The numbers the published domain hard-codes in its actions are 0-ary
;     numeric functions that the problem initialises (cpfleet's
;     DomainConstants).  Their published values, which make both domains
;     behave identically, are:
;       (time-addition-factor) 3         navigate/refuel duration multiplier
;       (explore-time-factor) 2          explore duration multiplier
;       (navigation-energy-reserve) 10   energy kept in reserve by navigate/explore
;       (refuel-energy-threshold) 0.3    refuel only at or below this fraction of capacity
;       (recharge-amount) 30             refuel time is recharge-amount / recharge rate
;       (undock-duration) 10   (send-duration) 30          (take-image-duration) 20
;       (take-sample-duration) 30   (target-approach-duration) 50   (target-id-duration) 50
;       (undock-energy) 0.1    (send-energy) 0.2           (action-energy) 0.2
;       (action-min-energy) 2  (send-image-min-energy) 10  (send-sample-min-energy) 2
;     The published storage tests `(>= data (- capacity 0))` and
;     `(< data (- capacity 0))` are written `(>= data capacity)` and
;     `(< data capacity)`, which are the same conditions.
;  4. `(docking_point ?wp)` marks every docking point, so a problem can name
;     more than the three docks of dock_pos1..3.  No action reads it (no action
;     reads dock_pos1..3 either); dock_pos1..3 stay declared for compatibility.
;  5. The requirements list only what the domain uses (:strips :typing :fluents
;     :durative-actions :equality); the published list also names
;     :disjunctive-preconditions and :universal-preconditions, which no action uses.
;  6. asv_wamv_navigate and rexrov_navigate require (not (= ?from ?to)).  A
;     navigation from a waypoint to itself lasts 0 (the problem's distance is 0),
;     so its own start and end interfere at one instant and no valid plan can
;     hold one (VAL rejects them too); the published domain leaves them to the
;     validator, and temporal planners then emit them (e.g. to re-deploy the
;     ASV at the dock it already is at), producing invalid plans.
;
; Kept on purpose: the published refuel semantics.  Each rexrov_refuelling
; consumes (robot_surface_deployed ?asv_wamv ?to) at its end, so a second refuel
; at the same dock needs the ASV to sail there again (asv_wamv_navigate), and
; refuelling leaves (robot_surface_at ?asv_wamv ?to) true without deleting the
; ASV's previous position, exactly as published.

(define (domain cpfleet_surface_auvs)

(:requirements :strips :typing :fluents :durative-actions :equality)

(:types
  waypoint           ; places of the arena
  observation_point  ; points of interest, each at a waypoint, where AUVs explore and inspect
  rexrov             ; the AUVs
  robot-surface      ; the surface vehicle that refuels AUVs
  sensors            ; on-board sensors (cameras and perception sensors)
)

(:predicates
  ; surface vehicle
  (robot_surface_at ?asv_wamv - robot-surface ?wp - waypoint)
  (robot_surface_available ?asv_wamv - robot-surface)
  (robot_surface_deployed ?asv_wamv - robot-surface ?wp - waypoint)

  ; AUVs
  (rexrov_at ?rov - rexrov ?wp - waypoint)
  (rexrov_available ?rov - rexrov)
  (rexrov_capable ?rov - rexrov)
  (rexrov_camera_free ?s - sensors)
  (rexrov_can_act ?rov - rexrov ?wp - waypoint)
  (rexrov_perception_sensor_free ?s - sensors)
  (rexrov_point_inspected ?wp - waypoint)
  (rexrov_docked ?rov - rexrov)
  (rexrov_undocked ?rov - rexrov)
  (rexrov_data_transmitted ?wp - waypoint)
  (rexrov_rotated ?rov - rexrov ?o - observation_point)
  (rexrov_approached ?rov - rexrov ?o - observation_point)
  (rexrov_ob_explored ?wp - waypoint ?o - observation_point)
  (rexrov_image_observed ?wp - waypoint ?o - observation_point)
  (rexrov_target_inquired ?wp - waypoint ?o - observation_point)
  (rexrov_samples_adquired ?wp - waypoint ?o - observation_point)
  (rexrov_on_board ?s - sensors ?rov - rexrov)
  (close_to ?wp ?dock - waypoint)

  ; places
  (control_centre_at ?wp - waypoint)
  (observation_at ?o - observation_point ?wp - waypoint)
  (channel_free ?wp - waypoint)
  (rexrov_dock_at ?wp - waypoint)
  (dock_pos1 ?wp - waypoint)
  (dock_pos2 ?wp - waypoint)
  (dock_pos3 ?wp - waypoint)
  (docking_point ?wp - waypoint)
)

(:functions
  ; surface vehicle (declared for compatibility; only the speed is used)
  (robot_surface_energy_capacity ?asv_wamv - robot-surface)
  (robot_surface_consumption_rate ?asv_wamv - robot-surface)
  (robot_surface_recharge_rate ?asv_wamv - robot-surface)
  (robot_surface_avg_forward_speed ?asv_wamv - robot-surface)
  (robot_surface_energy ?asv_wamv - robot-surface)

  ; AUVs
  (rexrov_energy_capacity ?rov - rexrov)
  (rexrov_consumption_rate ?rov - rexrov)      ; energy per metre
  (rexrov_recharge_rate ?rov - rexrov)
  (rexrov_avg_forward_speed ?rov - rexrov)     ; metres per second
  (rexrov_energy ?rov - rexrov)
  (rexrov_sample_data ?rov - rexrov)           ; sample storage in use
  (rexrov_sample_data_capacity ?rov - rexrov)
  (rexrov_image_data ?rov - rexrov)            ; image storage in use
  (rexrov_image_data_capacity ?rov - rexrov)

  ; places
  (distance ?wp1 ?wp2 - waypoint)
  (circle-perimeter)                           ; length of the circle flown by rexrov_explore_ob
  (total-distance)                             ; distance travelled so far (a cost metric)
  (ob_sample_inspection ?o - observation_point) ; sample storage one rexrov_take_sample_data uses
  (ob_image_capture ?o - observation_point)     ; image storage one rexrov_take_image uses

  ; domain constants (deviation 3)
  (time-addition-factor)
  (explore-time-factor)
  (navigation-energy-reserve)
  (refuel-energy-threshold)
  (recharge-amount)
  (undock-duration)
  (send-duration)
  (take-image-duration)
  (take-sample-duration)
  (target-approach-duration)
  (target-id-duration)
  (undock-energy)
  (send-energy)
  (action-energy)
  (action-min-energy)
  (send-image-min-energy)
  (send-sample-min-energy)
)

; ---------------------------------------------------------------- surface vehicle

(:durative-action asv_wamv_navigate
  :parameters (?asv_wamv - robot-surface ?from ?to - waypoint)
  :duration (= ?duration
               (* (/ (distance ?from ?to) (robot_surface_avg_forward_speed ?asv_wamv))
                  (time-addition-factor)))
  :condition (and
    (at start (not (= ?from ?to)))
    (at start (robot_surface_at ?asv_wamv ?from))
    (at start (robot_surface_available ?asv_wamv)))
  :effect (and
    (at start (not (robot_surface_at ?asv_wamv ?from)))
    (at start (not (robot_surface_available ?asv_wamv)))
    (at end (robot_surface_deployed ?asv_wamv ?to))
    (at end (robot_surface_available ?asv_wamv))
    (at end (robot_surface_at ?asv_wamv ?to))
    (at end (increase (total-distance) (distance ?from ?to))))
)

; ---------------------------------------------------------------- AUVs

(:durative-action rexrov_navigate
  :parameters (?rov - rexrov ?from ?to - waypoint)
  :duration (= ?duration
               (* (/ (distance ?from ?to) (rexrov_avg_forward_speed ?rov))
                  (time-addition-factor)))
  :condition (and
    (at start (not (= ?from ?to)))
    (over all (rexrov_can_act ?rov ?to))
    (at start (rexrov_at ?rov ?from))
    (at start (rexrov_undocked ?rov))
    (at start (rexrov_available ?rov))
    (at start (>= (rexrov_energy ?rov)
                  (+ (* (distance ?from ?to) (rexrov_consumption_rate ?rov))
                     (navigation-energy-reserve)))))
  :effect (and
    (at start (not (rexrov_available ?rov)))
    (at start (not (rexrov_at ?rov ?from)))
    (at end (rexrov_point_inspected ?to))
    (at end (rexrov_at ?rov ?to))
    (at end (rexrov_available ?rov))
    (at end (decrease (rexrov_energy ?rov) (* (distance ?from ?to) (rexrov_consumption_rate ?rov))))
    (at end (increase (total-distance) (distance ?from ?to))))
)

(:durative-action rexrov_refuelling
  :parameters (?asv_wamv - robot-surface ?rov - rexrov ?from ?to - waypoint)
  :duration (= ?duration
               (+ (* (/ (distance ?from ?to) (rexrov_avg_forward_speed ?rov))
                     (time-addition-factor))
                  (/ (recharge-amount) (rexrov_recharge_rate ?rov))))
  :condition (and
    (over all (close_to ?from ?to))
    (over all (rexrov_can_act ?rov ?to))
    (at start (rexrov_at ?rov ?from))
    (at start (rexrov_undocked ?rov))
    (at start (robot_surface_deployed ?asv_wamv ?to))
    (at start (>= (rexrov_energy ?rov) (* (distance ?from ?to) (rexrov_consumption_rate ?rov))))
    (at start (<= (rexrov_energy ?rov)
                  (* (rexrov_energy_capacity ?rov) (refuel-energy-threshold)))))
  :effect (and
    (at start (not (rexrov_undocked ?rov)))
    (at start (not (rexrov_at ?rov ?from)))
    (at end (rexrov_at ?rov ?to))
    (at end (robot_surface_at ?asv_wamv ?to))
    (at end (not (robot_surface_deployed ?asv_wamv ?to)))
    (at end (rexrov_docked ?rov))
    (at end (rexrov_dock_at ?to))
    (at end (assign (rexrov_energy ?rov) (rexrov_energy_capacity ?rov))))
)

(:durative-action rexrov_undock
  :parameters (?rov - rexrov ?wp - waypoint)
  :duration (= ?duration (undock-duration))
  :condition (and
    (over all (rexrov_can_act ?rov ?wp))
    (at start (rexrov_dock_at ?wp))
    (at start (rexrov_docked ?rov)))
  :effect (and
    (at start (not (rexrov_docked ?rov)))
    (at end (decrease (rexrov_energy ?rov) (undock-energy)))
    (at end (not (rexrov_dock_at ?wp)))
    (at end (rexrov_undocked ?rov)))
)

(:durative-action rexrov_explore_ob
  :parameters (?rov - rexrov ?wp - waypoint ?o - observation_point)
  :duration (= ?duration
               (* (/ (circle-perimeter) (rexrov_avg_forward_speed ?rov)) (explore-time-factor)))
  :condition (and
    (over all (rexrov_can_act ?rov ?wp))
    (over all (observation_at ?o ?wp))
    (over all (rexrov_at ?rov ?wp))
    (at start (rexrov_available ?rov))
    (at start (rexrov_point_inspected ?wp))
    (at start (>= (rexrov_energy ?rov)
                  (+ (* (circle-perimeter) (rexrov_consumption_rate ?rov))
                     (navigation-energy-reserve)))))
  :effect (and
    (at start (not (rexrov_available ?rov)))
    (at end (rexrov_ob_explored ?wp ?o))
    (at end (rexrov_rotated ?rov ?o))
    (at end (rexrov_available ?rov))
    (at end (rexrov_at ?rov ?wp))
    (at end (decrease (rexrov_energy ?rov) (* (circle-perimeter) (rexrov_consumption_rate ?rov))))
    (at end (increase (total-distance) (circle-perimeter))))
)

(:durative-action rexrov_send_sample_data
  :parameters (?rov - rexrov ?wp - waypoint)
  :duration (= ?duration (send-duration))
  :condition (and
    (over all (rexrov_can_act ?rov ?wp))
    (over all (rexrov_at ?rov ?wp))
    (over all (control_centre_at ?wp))
    (at start (>= (rexrov_sample_data ?rov) (rexrov_sample_data_capacity ?rov)))
    (at start (rexrov_available ?rov))
    (at start (>= (rexrov_energy ?rov) (send-sample-min-energy)))
    (at start (channel_free ?wp)))
  :effect (and
    (at start (not (rexrov_available ?rov)))
    (at start (not (channel_free ?wp)))
    (at end (assign (rexrov_sample_data ?rov) 0))
    (at end (channel_free ?wp))
    (at end (rexrov_available ?rov))
    (at end (rexrov_data_transmitted ?wp))
    (at end (decrease (rexrov_energy ?rov) (send-energy))))
)

(:durative-action rexrov_send_image_data
  :parameters (?rov - rexrov ?wp - waypoint)
  :duration (= ?duration (send-duration))
  :condition (and
    (over all (rexrov_can_act ?rov ?wp))
    (over all (rexrov_at ?rov ?wp))
    (over all (control_centre_at ?wp))
    (at start (>= (rexrov_image_data ?rov) (rexrov_image_data_capacity ?rov)))
    (at start (rexrov_available ?rov))
    (at start (>= (rexrov_energy ?rov) (send-image-min-energy)))
    (at start (channel_free ?wp)))
  :effect (and
    (at start (not (rexrov_available ?rov)))
    (at start (not (channel_free ?wp)))
    (at end (assign (rexrov_image_data ?rov) 0))
    (at end (channel_free ?wp))
    (at end (rexrov_available ?rov))
    (at end (rexrov_data_transmitted ?wp))
    (at end (decrease (rexrov_energy ?rov) (send-energy))))
)

(:durative-action rexrov_take_image
  :parameters (?rov - rexrov ?o - observation_point ?wp - waypoint ?s - sensors)
  :duration (= ?duration (take-image-duration))
  :condition (and
    (over all (rexrov_can_act ?rov ?wp))
    (over all (rexrov_at ?rov ?wp))
    (over all (observation_at ?o ?wp))
    (over all (rexrov_capable ?rov))
    (at start (rexrov_on_board ?s ?rov))
    (at start (rexrov_available ?rov))
    (at start (>= (rexrov_energy ?rov) (action-min-energy)))
    (at start (rexrov_camera_free ?s))
    (at start (> (ob_image_capture ?o) 0))
    (at start (< (rexrov_image_data ?rov) (rexrov_image_data_capacity ?rov))))
  :effect (and
    (at start (not (rexrov_available ?rov)))
    (at start (not (rexrov_camera_free ?s)))
    (at end (rexrov_available ?rov))
    (at end (rexrov_camera_free ?s))
    (at end (rexrov_image_observed ?wp ?o))
    (at end (decrease (rexrov_energy ?rov) (action-energy)))
    (at end (increase (rexrov_image_data ?rov) (ob_image_capture ?o))))
)

(:durative-action rexrov_target_approach
  :parameters (?rov - rexrov ?o - observation_point ?wp - waypoint)
  :duration (= ?duration (target-approach-duration))
  :condition (and
    (over all (rexrov_can_act ?rov ?wp))
    (over all (rexrov_at ?rov ?wp))
    (over all (observation_at ?o ?wp))
    (at start (rexrov_available ?rov))
    (at start (>= (rexrov_energy ?rov) (action-min-energy))))
  :effect (and
    (at start (not (rexrov_available ?rov)))
    (at end (rexrov_approached ?rov ?o))
    (at end (rexrov_available ?rov))
    (at end (decrease (rexrov_energy ?rov) (action-energy))))
)

(:durative-action rexrov_target_id
  :parameters (?rov - rexrov ?o - observation_point ?wp - waypoint ?s - sensors)
  :duration (= ?duration (target-id-duration))
  :condition (and
    (over all (rexrov_can_act ?rov ?wp))
    (over all (rexrov_at ?rov ?wp))
    (over all (observation_at ?o ?wp))
    (over all (rexrov_capable ?rov))
    (at start (rexrov_approached ?rov ?o))
    (at start (rexrov_on_board ?s ?rov))
    (at start (rexrov_available ?rov))
    (at start (>= (rexrov_energy ?rov) (action-min-energy)))
    (at start (rexrov_camera_free ?s))
    (at start (< (rexrov_image_data ?rov) (rexrov_image_data_capacity ?rov))))
  :effect (and
    (at start (not (rexrov_available ?rov)))
    (at start (not (rexrov_camera_free ?s)))
    (at end (rexrov_available ?rov))
    (at end (decrease (rexrov_energy ?rov) (action-energy)))
    (at end (rexrov_camera_free ?s))
    (at end (rexrov_target_inquired ?wp ?o))
    (at end (increase (rexrov_image_data ?rov) 1)))
)

(:durative-action rexrov_take_sample_data
  :parameters (?rov - rexrov ?o - observation_point ?wp - waypoint ?s - sensors)
  :duration (= ?duration (take-sample-duration))
  :condition (and
    (over all (rexrov_can_act ?rov ?wp))
    (over all (rexrov_at ?rov ?wp))
    (over all (observation_at ?o ?wp))
    (over all (rexrov_capable ?rov))
    (at start (rexrov_on_board ?s ?rov))
    (at start (rexrov_available ?rov))
    (at start (>= (rexrov_energy ?rov) (action-min-energy)))
    (at start (rexrov_perception_sensor_free ?s))
    (at start (> (ob_sample_inspection ?o) 0))
    (at start (< (rexrov_sample_data ?rov) (rexrov_sample_data_capacity ?rov))))
  :effect (and
    (at start (not (rexrov_available ?rov)))
    (at start (not (rexrov_perception_sensor_free ?s)))
    (at end (rexrov_available ?rov))
    (at end (rexrov_perception_sensor_free ?s))
    (at end (decrease (rexrov_energy ?rov) (action-energy)))
    (at end (rexrov_samples_adquired ?wp ?o))
    (at end (increase (rexrov_sample_data ?rov) (ob_sample_inspection ?o))))
)
)
