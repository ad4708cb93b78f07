"""The paper's studies as one command each: study files expanded into independent episodes, run in
parallel (local processes or Ray), gathered into JSON/CSV tables, figures and an HTML page."""
