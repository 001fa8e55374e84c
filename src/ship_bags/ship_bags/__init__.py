"""Mission bags: writer, reader, recorder node, player."""
