# Tests for coordinator/.
