; Malformed problem: a domain where a problem is expected.
(define (domain bad_case)  ; <- error
(:requirements :strips))
