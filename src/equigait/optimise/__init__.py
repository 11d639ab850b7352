"""The optimisation pipeline of the paper's Fig. 2: s-d range sweep, GrammarWriter, phenotype parser,
sequential / parallel / hybrid approaches, and a CMA-ES baseline."""
