"""Pages and tables built from episode records: the Markdown summary and the HTML report."""
