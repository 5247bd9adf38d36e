# The two commands of the README. Each sets up what it needs (idempotently) first.
.PHONY: demo test

demo:
	bash scripts/demo.sh

test:
	bash scripts/test.sh
