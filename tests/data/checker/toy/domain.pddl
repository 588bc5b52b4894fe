; A small domain exercising what the oil-platform domain does not use: a type
; hierarchy, a constant, at-end conditions, duration inequalities, ?duration
; in effects, scale-up, a plain :action, quantifiers, imply, or and equality.
(define (domain checker-toy)
  (:requirements :strips :typing :fluents :durative-actions :duration-inequalities
                 :negative-preconditions :disjunctive-preconditions :equality
                 :universal-preconditions :existential-preconditions)
  (:types rover drone - vehicle
          vehicle place - object)
  (:constants base - place)
  (:predicates
    (at ?v - vehicle ?p - place)
    (link ?a ?b - place)
    (free ?p - place)
    (visited ?p - place)
    (done ?v - vehicle))
  (:functions
    (fuel ?v - vehicle)
    (speed ?v - vehicle)
    (dist ?a ?b - place)
    (cost))
  (:durative-action move
    :parameters (?v - vehicle ?a ?b - place)
    :duration (and (>= ?duration (/ (dist ?a ?b) (speed ?v)))
                   (<= ?duration (* 2 (/ (dist ?a ?b) (speed ?v)))))
    :condition (and
      (at start (at ?v ?a))
      (at start (not (= ?a ?b)))
      (at start (>= (fuel ?v) (dist ?a ?b)))
      (over all (link ?a ?b))
      (at end (free ?b)))
    :effect (and
      (at start (not (at ?v ?a)))
      (at end (at ?v ?b))
      (at end (visited ?b))
      (at end (decrease (fuel ?v) (dist ?a ?b)))
      (at end (increase (cost) ?duration))))
  (:durative-action close
    :parameters (?p - place)
    :duration (= ?duration 5)
    :condition (at start (free ?p))
    :effect (and
      (at start (not (free ?p)))
      (at end (free ?p))))
  (:durative-action unlink
    :parameters (?a ?b - place)
    :duration (= ?duration 1)
    :condition (at start (link ?a ?b))
    :effect (at start (not (link ?a ?b))))
  (:action finish
    :parameters (?v - (either rover drone))
    :precondition (and
      (forall (?p - place) (imply (link base ?p) (visited ?p)))
      (exists (?p - place) (at ?v ?p))
      (or (not (done ?v)) (> (fuel ?v) 100)))
    :effect (and
      (done ?v)
      (scale-up (cost) 2))))
