"""Small helpers every layer uses: rigid transforms, safe XML, data paths, YAML line
numbers, atomic writes, worker processes, command-line number checks."""
