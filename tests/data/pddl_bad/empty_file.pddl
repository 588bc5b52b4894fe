; Malformed problem: a file with only a comment.
; nothing here
