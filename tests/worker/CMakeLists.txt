# Tests for worker/.
